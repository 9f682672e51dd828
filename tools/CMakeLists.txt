# The host tools (installed into bin/): batdeck-replay, batdeck-make-recording and batdeck-sim.
# Their tests run them on the bundled data in examples/data/.
include(GNUInstallDirs)

# Host tools: batdeck-replay (a recording through the sensing loop) and batdeck-make-recording
# (the generator of the bundled synthetic recording). Options with CLI11, output with fmt.
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
# batdeck-replay's summary (JSON) and the tools' pictures (tools/common/plot.hpp: cairo, PNG)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BATDECK_CAIRO REQUIRED IMPORTED_TARGET cairo fontconfig)

foreach(tool IN ITEMS replay make-recording)
    file(GLOB _sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${tool}/*.cpp")
    list(SORT _sources)
    add_executable(batdeck-${tool} ${_sources})
    # tools include their shared code as "common/..." and their own as "<tool>/..."
    target_include_directories(batdeck-${tool} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_link_libraries(batdeck-${tool} PRIVATE batdeck_host CLI11::CLI11 fmt::fmt)
    batdeck_set_warnings(batdeck-${tool})
    batdeck_set_sanitizers(batdeck-${tool})
endforeach()
target_link_libraries(batdeck-replay PRIVATE nlohmann_json::nlohmann_json
                                             PkgConfig::BATDECK_CAIRO)

if(BATDECK_BUILD_TESTS)
    # batdeck_tool_test(<test> <tool target or program> [ARGS a b ...] [EXIT 0|nonzero]
    #                   [STDOUT regex] [STDERR regex] [PNG file] [COMPARE fileA|fileB]
    #                   [INPUT file] [LABEL label])
    # runs the program through cmake/run_and_expect.cmake: its exit code (default 0), its output
    # against the regexes, a PNG it writes, two files that must be equal, a file on its stdin.
    function(batdeck_tool_test name tool)
        cmake_parse_arguments(PARSE_ARGV 2 T "" "EXIT;STDOUT;STDERR;PNG;COMPARE;INPUT;LABEL"
                              "ARGS")
        set(exe "${tool}")
        if(TARGET ${tool})
            set(exe "$<TARGET_FILE:${tool}>")
        endif()
        if(NOT DEFINED T_EXIT)
            set(T_EXIT 0)
        endif()
        # one quoted argument each (a regex or ARGS may hold ';'); an absent one defines nothing
        foreach(key ARGS STDOUT STDERR PNG COMPARE INPUT)
            set(_${key} "-DBATDECK_UNSET=")
        endforeach()
        foreach(key STDOUT STDERR PNG)
            if(DEFINED T_${key})
                set(_${key} "-DEXPECT_${key}=${T_${key}}")
            endif()
        endforeach()
        foreach(key ARGS COMPARE INPUT)
            if(DEFINED T_${key})
                set(_${key} "-D${key}=${T_${key}}")
            endif()
        endforeach()
        add_test(NAME ${name}
                 COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${exe}" "-DEXPECT_EXIT=${T_EXIT}" "${_ARGS}"
                         "${_STDOUT}" "${_STDERR}" "${_PNG}" "${_COMPARE}" "${_INPUT}"
                         -P "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
        if(DEFINED T_LABEL)
            set_tests_properties(${name} PROPERTIES LABELS ${T_LABEL} TIMEOUT 300)
        endif()
    endfunction()

    set(_data "${PROJECT_SOURCE_DIR}/examples/data")
    set(_log "${_data}/synthetic-flight.log")
    set(_head "^frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode,detector\n")
    # The bundled recording is exactly what the committed generator writes.
    batdeck_tool_test(recording.bundled_is_reproducible batdeck-make-recording
        ARGS ${CMAKE_CURRENT_BINARY_DIR}/synthetic-flight.log
        COMPARE "${CMAKE_CURRENT_BINARY_DIR}/synthetic-flight.log|${_log}")
    batdeck_tool_test(replay.bundled_recording batdeck-replay ARGS ${_log}
        STDOUT "${_head}0,0.000,224,3.0184,6293.0,0.050,0.00,ok,cruising,fixed\n"
        STDERR "frames 200 over 5.97 s: target 161, free 37, rejected 2")
    # the dead-bus frame 60 and the stale frame 90 are marked, and the controller stops
    batdeck_tool_test(replay.status_column batdeck-replay ARGS ${_log}
        STDOUT "\n60,1.800,,,,0.000,0.00,all_zero,dropout,fixed\n.*\n90,2.670,,,,0.000,0.00,stale,dropout,fixed\n")
    # --dump, --summary-json and --plot write their files; the summary's figures are the text's
    set(_out "${CMAKE_CURRENT_BINARY_DIR}/replay-out")
    file(MAKE_DIRECTORY "${_out}")
    batdeck_tool_test(replay.outputs batdeck-replay
        ARGS --dump ${_out}/dump.csv --summary-json ${_out}/summary.json --plot ${_out}/replay.png
             ${_log}
        PNG ${_out}/replay.png)
    batdeck_tool_test(replay.summary_json ${CMAKE_COMMAND} ARGS -E cat ${_out}/summary.json
        STDOUT "\"frames\": 200,.*\"targets\": 161,.*\"free\": 37,.*\"rejected\": 2,.*\"all-zero frame\": 1")
    # one filtered and one threshold row per processed frame (198 of 200), 340 values each
    batdeck_tool_test(replay.dump ${CMAKE_COMMAND} ARGS -E cat ${_out}/dump.csv
        STDOUT "^frame,t_s,row,0,1,2,[0-9,]*,339\n0,0.000,filtered,0,.*\n0,0.000,threshold,6000,.*\n59,1.770,threshold,[0-9,.]*\n61,1.830,filtered,.*\n199,5.970,threshold,6000[0-9,.]*\n$")
    set_tests_properties(replay.outputs PROPERTIES FIXTURES_SETUP replay_outputs)
    set_tests_properties(replay.summary_json replay.dump PROPERTIES FIXTURES_REQUIRED replay_outputs)
    # "-" reads standard input
    batdeck_tool_test(replay.stdin batdeck-replay ARGS - INPUT ${_log}
        STDOUT "${_head}0,0.000,224,3.0184,"
        STDERR "<stdin> \\(log, 340 samples.*frames 200 over 5.97 s")
    # an empty input is an error, not "frames 0"
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/empty.csv" "")
    batdeck_tool_test(replay.empty_input_is_an_error batdeck-replay
        ARGS ${CMAKE_CURRENT_BINARY_DIR}/empty.csv EXIT nonzero
        STDERR "empty.csv: no measurement in the input")
    # a log's header without rows, likewise (host::RecordingReader refuses both: kind empty)
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/header-only.log" "# batdeck-log 1\n# f_op_hz: 50000\n"
        "# odr_div: 4\n# samples: 340\n# period_s: 0.03\n# kind: amp\n")
    batdeck_tool_test(replay.header_only_log_is_an_error batdeck-replay
        ARGS ${CMAKE_CURRENT_BINARY_DIR}/header-only.log EXIT nonzero
        STDERR "header-only.log: no measurement in the input .empty recording.")
    # a timestamp that runs back stops the replay (the loop's clock would give dt 0)
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/back-in-time.log" "# batdeck-log 1\n# f_op_hz: 50000\n"
        "# odr_div: 4\n# samples: 3\n# period_s: 0.03\n# kind: amp\n0.06,1,2,3\n0.03,1,2,3\n")
    batdeck_tool_test(replay.decreasing_timestamp_is_an_error batdeck-replay
        ARGS --ringdown 1 ${CMAKE_CURRENT_BINARY_DIR}/back-in-time.log EXIT nonzero
        STDERR "back-in-time.log:8:1: timestamp 0.03 is earlier than the previous row's 0.06")
    # a row of one value is "1 value", not "1 values"
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/one-value.csv" "7\n")
    batdeck_tool_test(replay.format_sniff_counts_in_words batdeck-replay
        ARGS ${CMAKE_CURRENT_BINARY_DIR}/one-value.csv EXIT nonzero
        STDERR "the first row holds 1 value, neither 340 .amp. nor 680 .iq.")
    # a CSV that does not parse says why: another separator, or a log read as a CSV
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/semicolons.csv" "1;2;3\n4;5;6\n")
    batdeck_tool_test(replay.csv_names_the_separator batdeck-replay
        ARGS --format amp --samples 3 --ringdown 1 ${CMAKE_CURRENT_BINARY_DIR}/semicolons.csv
        EXIT nonzero STDERR "semicolons.csv:1:[0-9]+: .*separated by ';'")
    batdeck_tool_test(replay.log_read_as_csv_suggests_format_log batdeck-replay
        ARGS --format amp ${_log} EXIT nonzero
        STDERR "synthetic-flight.log:[0-9]+:[0-9]+: .*--format log")
    # 8-bit options show their default as a number in --help (CLI11 would print a character)
    batdeck_tool_test(replay.help_shows_numbers batdeck-replay ARGS --help
        STDOUT "--floor-frames [^\n]*=4\n")
    batdeck_tool_test(replay.runtime_shape batdeck-replay ARGS --ks 5 --kf 3 --ringdown 25 ${_log}
        STDERR "runtime pipeline: K_s 5, K_f 3, ringdown 25")
    # the detector column: the adaptive detector decides with the reference rule until it has
    # calibrated (calibration_frames valid frames), then with its own
    batdeck_tool_test(replay.adaptive_detector batdeck-replay ARGS --detector adaptive ${_log}
        STDOUT "^[^\n]*\n0,0.000,[^\n]*,calibrating\n.*,calibrating\n[^\n]*,adaptive\n"
        STDERR "adaptive_pipeline.*false-alarm estimate: [0-9]+ isolated.*adaptive: calibrated on I/Q frames at valid frame 10 .*no free-space start.*adaptive: ringdown template .I/Q. learned from [0-9]+ frames, it sinks below 6000 LSB at sample [0-9]+ ")
    # an adaptive option with the fixed detector is refused, not silently ignored
    batdeck_tool_test(replay.adaptive_option_needs_adaptive_detector batdeck-replay
        ARGS --level-spreads 2 ${_log} EXIT nonzero
        STDERR "--level-spreads sets the adaptive detector; add --detector adaptive")
    batdeck_tool_test(replay.rejects_bad_options batdeck-replay ARGS --ks 6 ${_log} EXIT nonzero
        STDERR "K_s must be 1..1024 and odd or a power of two")
    # refused adaptive settings name the options that disagree
    batdeck_tool_test(replay.adaptive_settings_refused_with_cause batdeck-replay
        ARGS --detector adaptive --calibration-frames 3 --floor-frames 4 ${_log} EXIT nonzero
        STDERR "--calibration-frames .3. must exceed --floor-frames .4.")
    batdeck_tool_test(replay.missing_file batdeck-replay
        ARGS ${CMAKE_CURRENT_BINARY_DIR}/no-such-file.csv EXIT nonzero STDERR "no-such-file.csv")
    # a malformed FILE.truth.csv beside a CSV stops the replay with its reason; with
    # --truth-distance (the truth the user chose) it is not read at all
    string(REPEAT "1000," 19 _row20)
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad-truth.csv" "${_row20}1000\n${_row20}1000\n")
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad-truth.truth.csv" "x,y\n")
    batdeck_tool_test(replay.malformed_truth_beside_is_an_error batdeck-replay
        ARGS --format amp --samples 20 --ringdown 1 ${CMAKE_CURRENT_BINARY_DIR}/bad-truth.csv
        EXIT nonzero STDERR "bad-truth.truth.csv:1:1: the header names no 'frame' column")
    batdeck_tool_test(replay.truth_distance_ignores_the_file_beside batdeck-replay
        ARGS --format amp --samples 20 --ringdown 1 --truth-distance 0.05
             ${CMAKE_CURRENT_BINARY_DIR}/bad-truth.csv
        STDERR "note: [^\n]*bad-truth.truth.csv left out .--truth-distance; its header does not read.*against the ground truth \\(--truth-distance 0.050 m")
    # Malformed input: non-zero exit and the located message file:line:column: reason.
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad-amplitudes.csv" "1,2,3\n4,x,6\n")
    batdeck_tool_test(replay.malformed_csv_is_located batdeck-replay
        ARGS --format amp --samples 3 --ringdown 1 ${CMAKE_CURRENT_BINARY_DIR}/bad-amplitudes.csv
        EXIT nonzero STDERR "bad-amplitudes.csv:2:3: ")

    # The user trial's silent traps (docs/tools.md). A 340-sample amplitude CSV of 12 frames.
    set(_t "${CMAKE_CURRENT_BINARY_DIR}/trial")
    file(MAKE_DIRECTORY "${_t}")
    string(REPEAT "1500," 339 _row)
    string(REPEAT "${_row}1500\n" 12 _rows)
    file(WRITE "${_t}/wall.csv" "${_rows}")
    file(WRITE "${_t}/untimed.csv" "${_rows}")
    set(_th "frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb,saturated,obstacle,material\n")
    set(_trow ",1,2.0000,149,143,156,5000,0,wall,concrete\n")
    file(WRITE "${_t}/wall.truth.csv" "${_th}0,0.000000${_trow}1,0.208333${_trow}2,0.416667${_trow}")
    # --truth-distance beyond the frame: refused, with the largest distance the frame covers
    batdeck_tool_test(replay.truth_distance_beyond_the_frame batdeck-replay
        ARGS --format amp --truth-distance 10 ${_t}/wall.csv EXIT 2
        STDERR "--truth-distance 10 m: its echo .samples 727-739. lies beyond the frame's 340 samples; the frame covers echoes up to 4.514 m")
    # a truth file for 3 of the 12 frames: the summary says so (text and JSON); its t_s are the
    # frames' times, the frames without a row come one --period-ms later each
    batdeck_tool_test(replay.partial_truth_is_reported batdeck-replay
        ARGS --format amp --period-ms 208.333 --summary-json ${_t}/partial.json ${_t}/wall.csv
        STDOUT "\n1,0.208,[^\n]*\n2,0.417,[^\n]*\n3,0.625,.*\n11,2.292,"
        STDERR "3 processed frames with truth.*truth for 3 of 12 frames: 9 without a truth row, not scored")
    batdeck_tool_test(replay.partial_truth_json ${CMAKE_COMMAND} ARGS -E cat ${_t}/partial.json
        STDOUT "\"frames_with_truth\": 3,\n    \"frames_without_truth\": 9,")
    set_tests_properties(replay.partial_truth_is_reported PROPERTIES FIXTURES_SETUP replay_partial)
    set_tests_properties(replay.partial_truth_json PROPERTIES FIXTURES_REQUIRED replay_partial)
    # a header-only truth file is truth for no frame (as Python's truth with known all False)
    file(WRITE "${_t}/header-only.truth.csv" "${_th}")
    batdeck_tool_test(replay.header_only_truth batdeck-replay
        ARGS --format amp --truth ${_t}/header-only.truth.csv ${_t}/untimed.csv
        STDERR "0 processed frames with truth.*truth for 0 of 12 frames")
    # a CSV without a truth file: frame index x --period-ms, which may be fractional
    batdeck_tool_test(replay.fractional_period batdeck-replay
        ARGS --format amp --period-ms 208.333 ${_t}/untimed.csv
        STDOUT "\n1,0.208,[^\n]*\n2,0.417,.*\n11,2.292," STDERR "frames 12 over 2.29 s")
    # a span that ends before it starts is refused where it starts
    file(WRITE "${_t}/bad-span.truth.csv" "${_th}0,0,1,2.0,149,156,143,5000,0,wall,concrete\n")
    batdeck_tool_test(replay.truth_span_backwards batdeck-replay
        ARGS --format amp --truth ${_t}/bad-span.truth.csv ${_t}/untimed.csv EXIT nonzero
        STDERR "bad-span.truth.csv:2:15: first_index 156 after last_index 143")
    # adaptive-static runs K_s 8: --ks 8 is accepted, any other K_s refused in those words
    batdeck_tool_test(replay.adaptive_static_accepts_ks_8 batdeck-replay
        ARGS --detector adaptive-static --ks 8 ${_log} STDERR "adaptive_static_pipeline")
    batdeck_tool_test(replay.adaptive_static_refuses_other_ks batdeck-replay
        ARGS --detector adaptive-static --ks 3 ${_log} EXIT 2
        STDERR "--detector adaptive-static runs K_s 8 .--ks 3 refused; give --ks 8 or leave it out")
    # a negative seed is refused (CLI11 would read -1 as 4294967295)
    batdeck_tool_test(replay.negative_seed_is_refused batdeck-replay
        ARGS --seed -1 ${_log} EXIT nonzero STDERR "--seed: must not be negative, found -1")
    # a shape refused by the pipeline says with which numbers (a 12-sample log and the default
    # --ringdown 20 only said "ringdown mask must be shorter than the frame")
    file(WRITE "${_t}/twelve.log" "# batdeck-log 1\n# f_op_hz: 50000\n# odr_div: 4\n# samples: 12\n# period_s: 0.03\n# kind: amp\n0,1,2,3,4,5,6,7,8,9,10,11,12\n")
    batdeck_tool_test(replay.shape_refusal_names_the_numbers batdeck-replay
        ARGS ${_t}/twelve.log EXIT nonzero
        STDERR "twelve.log: ringdown mask must be shorter than the frame: --ks 3, --kf 1, --ringdown 20, 12 samples per frame")
    # a period the listening time does not fit says with which numbers (--fop-hz 45000 on a
    # CSV: 340 samples take 30.22 ms, the default --period-ms is 30)
    batdeck_tool_test(replay.period_refusal_names_the_numbers batdeck-replay
        ARGS --format amp --fop-hz 45000 ${_t}/untimed.csv EXIT nonzero
        STDERR "cannot start: period must cover the listening time and be at most 10 s .--period-ms 30; 340 samples at 45000 Hz / 4 take 30.22 ms.")
    # a directory opens as a stream on Linux and then fails to read: say what it is
    batdeck_tool_test(replay.directory_is_refused batdeck-replay
        ARGS ${_data} EXIT nonzero STDERR "data: cannot open: is a directory\n")
    # NaN passes CLI11's range checks (its comparisons are false): every ranged option refuses
    # it by name, instead of dropping the scoring (--truth-distance) or reaching the library
    batdeck_tool_test(replay.nan_truth_distance_is_refused batdeck-replay
        ARGS --truth-distance nan ${_log} EXIT nonzero
        STDERR "--truth-distance: must be a finite number, found nan")
    batdeck_tool_test(replay.nan_spreads_are_refused batdeck-replay
        ARGS --detector adaptive --level-spreads nan ${_log} EXIT nonzero
        STDERR "--level-spreads: must be a finite number, found nan")
    # the adaptive JSON object carries what the text says: I/Q on the bundled log ...
    batdeck_tool_test(replay.adaptive_json_iq batdeck-replay
        ARGS --detector adaptive --summary-json ${_t}/adaptive-iq.json ${_log})
    batdeck_tool_test(replay.adaptive_json_iq_check ${CMAKE_COMMAND}
        ARGS -E cat ${_t}/adaptive-iq.json
        STDOUT "\"calibrated\": true,\n    \"calibration_frames\": 10,\n    \"calibrated_at_valid_frame\": 10,\n    \"calibrated_on\": \"iq\",.*\"noise_spread_lsb\": [0-9.]+,.*\"ringdown_template_learned\": true,\n    \"magnitude_tail_learned\": false,")
    # ... amplitudes (the magnitude-domain tail), and not calibrated (null, not a number)
    batdeck_tool_test(replay.adaptive_json_amp batdeck-replay
        ARGS --format amp --detector adaptive --summary-json ${_t}/adaptive-amp.json ${_t}/untimed.csv)
    batdeck_tool_test(replay.adaptive_json_amp_check ${CMAKE_COMMAND}
        ARGS -E cat ${_t}/adaptive-amp.json
        STDOUT "\"calibrated_on\": \"amp\",.*\"ringdown_template_learned\": false,\n    \"magnitude_tail_learned\": true,")
    batdeck_tool_test(replay.adaptive_json_uncalibrated batdeck-replay
        ARGS --format amp --detector adaptive --calibration-frames 20
             --summary-json ${_t}/adaptive-none.json ${_t}/untimed.csv)
    batdeck_tool_test(replay.adaptive_json_uncalibrated_check ${CMAKE_COMMAND}
        ARGS -E cat ${_t}/adaptive-none.json
        STDOUT "\"calibrated\": false,.*\"calibrated_at_valid_frame\": null,\n    \"calibrated_on\": null,.*\"noise_spread_lsb\": null,")
    foreach(_k IN ITEMS iq amp uncalibrated)
        set_tests_properties(replay.adaptive_json_${_k} PROPERTIES FIXTURES_SETUP replay_json_${_k})
        set_tests_properties(replay.adaptive_json_${_k}_check PROPERTIES
                             FIXTURES_REQUIRED replay_json_${_k})
    endforeach()
endif()

# ---------------------------------------------------------------------------------------------
# batdeck-sim: the echo and flight simulator (tools/sim). Needs batdeck::sim (Eigen),
# nlohmann-json (scene files) and cairo (the pictures); all from Debian (scripts/setup-debian.sh).
# ---------------------------------------------------------------------------------------------
if(TARGET batdeck_sim AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim/main.cpp")
    find_package(Threads REQUIRED)
    file(GLOB BATDECK_SIM_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp")
    list(SORT BATDECK_SIM_SOURCES)
    add_executable(batdeck-sim ${BATDECK_SIM_SOURCES})
    target_include_directories(batdeck-sim PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
    target_link_libraries(batdeck-sim PRIVATE batdeck_sim CLI11::CLI11 fmt::fmt
                                              nlohmann_json::nlohmann_json PkgConfig::BATDECK_CAIRO
                                              Threads::Threads)
    batdeck_set_warnings(batdeck-sim)
    batdeck_set_sanitizers(batdeck-sim)

    if(BATDECK_BUILD_TESTS)
        set(_sim_out "${CMAKE_CURRENT_BINARY_DIR}/sim-test-out")
        set(_bin "${CMAKE_CURRENT_BINARY_DIR}")
        # explore: the header of results.csv, the table on stdout, the pictures
        batdeck_tool_test(sim.explore_small batdeck-sim LABEL sim
            ARGS explore --flights 2 --sensor both --seed 3 --max-time 20 --out ${_sim_out}
            STDOUT "Random exploration, ultrasound.*Time / distance until crash"
            STDERR "wrote .*results.csv")
        # a recording of a simulated flight goes through batdeck-replay
        batdeck_tool_test(sim.record_then_replay batdeck-sim LABEL sim
            ARGS record --seconds 1.5 --seed 2 --log ${_bin}/sim-flight.log
            STDERR "replay it with")
        batdeck_tool_test(sim.replay_of_recording batdeck-replay LABEL sim
            ARGS ${_bin}/sim-flight.log STDOUT "${_head}0,0.000,"
            STDERR "frames [0-9]+ over [0-9.]+ s: target")
        # record --profile real (issue 11): a real-sensor recording with truth (issue 14),
        # as a version-2 batdeck log and as an amplitude CSV, both read by batdeck-replay
        set(_real_log "${_bin}/real-stand.log")
        set(_real_csv "${_bin}/real-stand.csv")
        batdeck_tool_test(sim.record_real_log batdeck-sim LABEL sim
            ARGS record --profile real --preset horizontal-2m --frames 30 --rate 33 --seed 4
                 --log ${_real_log}
            STDERR "real-sensor profile horizontal-2m .*30 frames at 33.0 Hz.*replay it with")
        batdeck_tool_test(sim.replay_real_log batdeck-replay LABEL sim ARGS ${_real_log}
            STDOUT "^frame,t_s," STDERR "frames 30 over 0.88 s.*against the ground truth \\(its truth lines, 30 processed frames with truth\\): first detection on the echo in [0-9]+ of [0-9]+ frames")
        batdeck_tool_test(sim.record_real_amp batdeck-sim LABEL sim
            ARGS record --profile real --preset generic --floor 3000 --echo-to-floor 2.5 --wall 1.5
                 --angle 30 --material glass --frames 25 --format amp --csv ${_real_csv}
            STDERR "glass wall at 1.50 m, 30 deg, 25 frames.*truth: .*real-stand.truth.csv")
        batdeck_tool_test(sim.replay_real_amp batdeck-replay LABEL sim
            ARGS --format amp ${_real_csv} STDERR "frames 25 over")
        # the adaptive detectors calibrate on amplitudes with the wall in view from frame 0
        batdeck_tool_test(sim.replay_real_amp_adaptive batdeck-replay LABEL sim
            ARGS --format amp --detector adaptive-static ${_real_csv}
            STDERR "adaptive_static_pipeline .*adaptive: calibrated on amplitude frames at valid frame 10 ")
        # ... and the summary scores them against the FILE.truth.csv beside the CSV (or --truth)
        batdeck_tool_test(sim.replay_real_amp_truth batdeck-replay LABEL sim
            ARGS --format amp --detector adaptive ${_real_csv} --summary-json ${_bin}/real-amp.json
            STDERR "against the ground truth \\([^,]*real-stand.truth.csv, 25 processed frames with truth\\): first detection on the echo in [0-9]+ of [0-9]+ frames with an echo .*of them, once the adaptive rule was in use \\(15 frames\\): on the echo in [0-9]+ of [0-9]+")
        batdeck_tool_test(sim.replay_real_amp_truth_from_stdin batdeck-replay LABEL sim
            ARGS --format amp --truth ${_bin}/real-stand.truth.csv - INPUT ${_real_csv}
            STDERR "<stdin> .*against the ground truth \\([^,]*real-stand.truth.csv, 25 processed")
        # a static scene's measured distance as the truth of every frame (real recordings)
        batdeck_tool_test(sim.replay_real_log_truth_distance batdeck-replay LABEL sim
            ARGS --truth-distance 2.0 ${_real_log}
            STDERR "against the ground truth \\(--truth-distance 2.000 m, an echo at samples 144-156, 30 processed frames with truth\\)")
        # ... and the truth file beside a CSV still gives its frames their times (4.8 Hz: 24
        # steps of 0.208 s; the 30 ms default made it 0.72 s)
        batdeck_tool_test(sim.replay_real_amp_truth_distance_keeps_times batdeck-replay LABEL sim
            ARGS --format amp --truth-distance 1.3 ${_real_csv}
            STDERR "frames 25 over 5.00 s.*against the ground truth \\(--truth-distance 1.300 m")
        batdeck_tool_test(sim.replay_truth_file_for_a_log_is_refused batdeck-replay LABEL sim
            ARGS --truth ${_bin}/real-stand.truth.csv ${_real_log} EXIT nonzero
            STDERR "--truth names a CSV recording's truth file; a batdeck log carries its own")
        batdeck_tool_test(sim.replay_two_truths_are_refused batdeck-replay LABEL sim
            ARGS --truth ${_bin}/real-stand.truth.csv --truth-distance 1.5 ${_real_csv}
            EXIT nonzero STDERR "--truth and --truth-distance name two ground truths")
        batdeck_tool_test(sim.replay_missing_truth_file batdeck-replay LABEL sim
            ARGS --format amp --truth ${_bin}/no-such.truth.csv ${_real_csv} EXIT nonzero
            STDERR "no-such.truth.csv: cannot open")
        batdeck_tool_test(sim.record_real_flight batdeck-sim LABEL sim
            ARGS record --profile real --flight --frames 20 --rate 10 --seed 3
                 --log ${_bin}/real-flight.log
            STDERR "a flight in office, 20 frames at 10.0 Hz")
        # a negative seed or thread count is refused, as batdeck-replay refuses it (CLI11
        # would read --seed -1 as 2^64 - 1)
        batdeck_tool_test(sim.negative_seed_is_refused batdeck-sim LABEL sim
            ARGS record --profile real --frames 5 --seed -1 --log ${_bin}/never.log
            EXIT nonzero STDERR "--seed: must not be negative, found -1")
        batdeck_tool_test(sim.negative_jobs_is_refused batdeck-sim LABEL sim
            ARGS explore --flights 1 --max-time 1 --jobs -1 --no-pictures --out ${_bin}/never
            EXIT nonzero STDERR "--jobs: must not be negative, found -1")
        batdeck_tool_test(sim.nan_echo_to_floor_is_refused batdeck-sim LABEL sim
            ARGS record --profile real --preset generic --echo-to-floor nan --frames 5
                 --log ${_bin}/never.log
            EXIT nonzero STDERR "--echo-to-floor: must be a finite number, found nan")
        batdeck_tool_test(sim.nan_seconds_is_refused batdeck-sim LABEL sim
            ARGS record --seconds nan --log ${_bin}/never.log
            EXIT nonzero STDERR "--seconds: must be a finite number, found nan")
        # a scene whose start area has no free point: every flight started inside the
        # obstacle and "crashed" at 0 s
        file(WRITE "${_bin}/blocked.json" "{\"name\": \"blocked\", \"area\": {\"min\": [0.1, 0.1], \"max\": [9.9, 6.9]}, \"flight_height_m\": 0.7, \"floor\": \"carpet\", \"obstacles\": [{\"name\": \"block\", \"shape\": \"box\", \"material\": \"concrete\", \"center\": [5, 3.5], \"size\": [12, 9], \"z\": [0, 2.8], \"yaw_deg\": 0}]}\n")
        batdeck_tool_test(sim.explore_refuses_a_blocked_start_area batdeck-sim LABEL sim
            ARGS explore --scene ${_bin}/blocked.json --flights 1 --max-time 2 --no-pictures
                 --out ${_bin}/never
            EXIT nonzero STDERR "scene 'blocked': no point of its area is 0.50 m clear")
        batdeck_tool_test(sim.record_refuses_a_blocked_start_area batdeck-sim LABEL sim
            ARGS record --profile real --flight --scene ${_bin}/blocked.json --frames 5
                 --log ${_bin}/never.log
            EXIT nonzero STDERR "scene 'blocked': no point of its area is 0.50 m clear")
        batdeck_tool_test(sim.record_real_refuses_floor_with_preset batdeck-sim LABEL sim
            ARGS record --profile real --preset circular-2m --floor 3000 --log ${_bin}/never.log
            EXIT nonzero STDERR "--floor and --echo-to-floor need --preset generic")
        # an option of the other profile or format is refused, not silently ignored
        batdeck_tool_test(sim.record_real_refuses_seconds batdeck-sim LABEL sim
            ARGS record --profile real --seconds 1 --log ${_bin}/never.log
            EXIT nonzero STDERR "--seconds sets the simulated flight .*give --frames and --rate")
        batdeck_tool_test(sim.record_real_refuses_fop batdeck-sim LABEL sim
            ARGS record --profile real --frames 5 --fop-hz 45000 --log ${_bin}/never.log
            EXIT nonzero STDERR "--fop-hz sets the simulated I/Q sensor .--profile sim.")
        batdeck_tool_test(sim.record_real_csv_needs_format_amp batdeck-sim LABEL sim
            ARGS record --profile real --frames 5 --csv ${_bin}/never.csv
            EXIT nonzero STDERR "--csv writes an amplitude CSV: add --format amp")
        batdeck_tool_test(sim.record_real_amp_refuses_log batdeck-sim LABEL sim
            ARGS record --profile real --frames 5 --format amp --log ${_bin}/never.log
            EXIT nonzero STDERR "--log names a batdeck log; with --format amp give --csv")
        batdeck_tool_test(sim.record_flight_refuses_real_options batdeck-sim LABEL sim
            ARGS record --frames 5 --log ${_bin}/never.log
            EXIT nonzero STDERR "--frames sets the real-sensor profile: add --profile real")
        batdeck_tool_test(sim.record_real_flight_refuses_stand_options batdeck-sim LABEL sim
            ARGS record --profile real --flight --wall 1.0 --frames 5 --log ${_bin}/never.log
            EXIT nonzero STDERR "--wall sets the static stand scene; --flight flies the scene")
        batdeck_tool_test(sim.record_real_stand_refuses_scene batdeck-sim LABEL sim
            ARGS record --profile real --scene ${_bin}/no-such.json --frames 5
                 --log ${_bin}/never.log
            EXIT nonzero STDERR "--scene is the room of a flight: add --flight")
        # explore: options that would fly other flights than asked, or change nothing
        batdeck_tool_test(sim.explore_sensors_refuse_detector_both batdeck-sim LABEL sim
            ARGS explore --sensors us-x4 --detector both --flights 1 --out ${_bin}/never
            EXIT nonzero STDERR "with --sensors the ultrasound sensors fly one detector")
        batdeck_tool_test(sim.explore_sensors_refuse_sensor batdeck-sim LABEL sim
            ARGS explore --sensors us-x4 --sensor tof --flights 1 --out ${_bin}/never
            EXIT nonzero STDERR "--sensors names the sensors; leave out --sensor")
        batdeck_tool_test(sim.explore_memory_hold_needs_sensors batdeck-sim LABEL sim
            ARGS explore --memory-hold 1 --flights 1 --out ${_bin}/never
            EXIT nonzero STDERR "--memory-hold sets the obstacle picture of --sensors")
        batdeck_tool_test(sim.explore_tof_refuses_detector batdeck-sim LABEL sim
            ARGS explore --sensor tof --detector adaptive --flights 1 --out ${_bin}/never
            EXIT nonzero STDERR "--detector chooses the ultrasound detector")
        # a yaw the sensor array would refuse: the flight did not start and counted as no crash
        batdeck_tool_test(sim.explore_refuses_an_absurd_yaw batdeck-sim LABEL sim
            ARGS explore --sensors us@720 --flights 1 --out ${_bin}/never
            EXIT nonzero STDERR "the yaw after @ must be within -360 .. 360 degrees")
        set_tests_properties(sim.record_real_log PROPERTIES FIXTURES_SETUP sim_real_log)
        set_tests_properties(sim.replay_real_log sim.replay_real_log_truth_distance
            sim.replay_truth_file_for_a_log_is_refused PROPERTIES FIXTURES_REQUIRED sim_real_log)
        set_tests_properties(sim.record_real_amp PROPERTIES FIXTURES_SETUP sim_real_amp)
        set_tests_properties(sim.replay_real_amp sim.replay_real_amp_adaptive
            sim.replay_real_amp_truth sim.replay_real_amp_truth_from_stdin
            sim.replay_missing_truth_file sim.replay_two_truths_are_refused
            sim.replay_truth_file_for_a_log_is_refused PROPERTIES FIXTURES_REQUIRED sim_real_amp)
        set_tests_properties(sim.record_then_replay PROPERTIES FIXTURES_SETUP sim_recording)
        set_tests_properties(sim.replay_of_recording PROPERTIES FIXTURES_REQUIRED sim_recording)
        # the bundled office scene file is the built-in office
        batdeck_tool_test(sim.office_scene_file batdeck-sim LABEL sim
            ARGS scene --write ${_bin}/office.json
            COMPARE "${_bin}/office.json|${_data}/scenes/office.json")
        # a scene file with an error: the message names the file and the field
        file(WRITE "${_bin}/bad-scene.json"
             "{\"area\": {\"min\": [0, 0], \"max\": [5, 5]}, \"obstacles\": [\n"
             "  {\"name\": \"wall\", \"shape\": \"box\", \"material\": \"concreet\",\n"
             "   \"center\": [1, 1], \"size\": [1, 1], \"z\": [0, 2]}]}\n")
        batdeck_tool_test(sim.scene_error_names_file_and_field batdeck-sim LABEL sim
            ARGS explore --flights 1 --scene ${_bin}/bad-scene.json --out ${_sim_out}
            EXIT nonzero STDERR "bad-scene.json: obstacles\\[0\\].material: unknown material")
        # the flown paths as CSV beside the pictures
        batdeck_tool_test(sim.paths_csv ${CMAKE_COMMAND} LABEL sim
            ARGS -E cat ${_sim_out}/paths-us.csv ${_sim_out}/flights/tof-02.csv
            STDOUT "^flight,t_s,x_m,y_m,yaw_deg,detected_m\n1,0.000,[-0-9.]+,[-0-9.]+,[-0-9.]+,.*\n2,[0-9.]+,.*t_s,x_m,y_m,yaw_deg,detected_m\n0.000,")
        set_tests_properties(sim.explore_small PROPERTIES FIXTURES_SETUP sim_explore_small)
        set_tests_properties(sim.paths_csv PROPERTIES FIXTURES_REQUIRED sim_explore_small)
        # output folders are created; the floor plan is drawn (metre axes, scale bar)
        set(_sim_new "${_bin}/sim-new-folder")
        file(REMOVE_RECURSE "${_sim_new}")
        batdeck_tool_test(sim.scene_creates_folders batdeck-sim LABEL sim
            ARGS scene --write ${_sim_new}/a/office.json --png ${_sim_new}/b/office.png
            PNG ${_sim_new}/b/office.png
            COMPARE "${_sim_new}/a/office.json|${_data}/scenes/office.json")
        batdeck_tool_test(sim.record_creates_folders batdeck-sim LABEL sim
            ARGS record --seconds 0.3 --log ${_sim_new}/c/d/flight.log STDERR "replay it with")
        # nothing detected reads "—", not "0/N (0.00 m)"
        batdeck_tool_test(sim.characterize_dash_when_nothing_detected batdeck-sim LABEL sim
            ARGS characterize --measurements 3 --out ${_bin}/sim-char-out
            STDOUT "0/3 \\(—\\)")
        # 8-bit options print as numbers in every tool's --help; the hover is the adaptive
        # detector's calibration, whatever its length
        batdeck_tool_test(sim.help_shows_numbers batdeck-sim LABEL sim ARGS explore --help
            STDOUT "--flights INT:INT in \\[1 - 100000\\]=10.*calibration, [1-9][0-9]*; 0: none")
        # a '|' inside a Markdown table cell is escaped (\|), so it does not split the cell
        # (one short flight with each detector: the comparison table holds such a cell)
        set(_sim_both "${_bin}/sim-both-out")
        batdeck_tool_test(sim.report_escapes_table_cells batdeck-sim LABEL sim
            ARGS explore --flights 1 --sensor us --detector both --seed 3 --max-time 5
                 --no-pictures --out ${_sim_both}
            STDERR "wrote .*report.md")
        batdeck_tool_test(sim.report_escapes_table_cells_check ${CMAKE_COMMAND} LABEL sim
            ARGS -E cat ${_sim_both}/report.md
            STDOUT "\n\\| mean \\\\\\|reported - true\\\\\\| of the right detections \\| [^|\n]+ \\| [^|\n]+ \\|\n")
        set_tests_properties(sim.report_escapes_table_cells PROPERTIES FIXTURES_SETUP sim_both)
        set_tests_properties(sim.report_escapes_table_cells_check PROPERTIES
                             FIXTURES_REQUIRED sim_both)
    endif()
endif()

# every tool reports the release (include/batdeck/version.hpp, docs/compatibility.md)
if(BATDECK_BUILD_TOOLS AND BATDECK_BUILD_TESTS)
    foreach(_tool IN ITEMS batdeck-replay batdeck-make-recording batdeck-sim)
        if(TARGET ${_tool})
            add_test(NAME tools.version.${_tool}
                COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:${_tool}> -DARGS=--version
                        -DEXPECT_EXIT=0 "-DEXPECT_STDOUT=^${_tool} ${PROJECT_VERSION}\n$"
                        -P "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
        endif()
    endforeach()
endif()

if(BATDECK_INSTALL)
    set(_batdeck_tools batdeck-replay batdeck-make-recording)
    if(TARGET batdeck-sim)
        list(APPEND _batdeck_tools batdeck-sim)
    endif()
    install(TARGETS ${_batdeck_tools} RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
    install(DIRECTORY "${PROJECT_SOURCE_DIR}/examples/data/"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/batdeck")
endif()
