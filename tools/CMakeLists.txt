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
    set(_expect "${PROJECT_SOURCE_DIR}/cmake/run_and_expect.cmake")
    set(_data "${PROJECT_SOURCE_DIR}/examples/data")
    # The bundled recording is exactly what the committed generator writes.
    add_test(NAME recording.bundled_is_reproducible
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-make-recording>
                -DARGS=${CMAKE_CURRENT_BINARY_DIR}/synthetic-flight.log -DEXPECT_EXIT=0
                -DCOMPARE=${CMAKE_CURRENT_BINARY_DIR}/synthetic-flight.log|${_data}/synthetic-flight.log
                -P ${_expect})
    add_test(NAME replay.bundled_recording
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                -DARGS=${_data}/synthetic-flight.log -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=^frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode\n0,0.000,224,3.0184,6293.0,0.050,0.00,ok,cruising\n"
                "-DEXPECT_STDERR=frames 200 over 5.97 s: target 161, free 37, rejected 2"
                -P ${_expect})
    # the dead-bus frame 60 and the stale frame 90 are marked, and the controller stops
    add_test(NAME replay.status_column
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                -DARGS=${_data}/synthetic-flight.log -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=\n60,1.800,,,,0.000,0.00,all_zero,dropout\n.*\n90,2.670,,,,0.000,0.00,stale,dropout\n"
                -P ${_expect})
    # --dump, --summary-json and --plot write their files; the summary's figures are the text's
    set(_out "${CMAKE_CURRENT_BINARY_DIR}/replay-out")
    file(MAKE_DIRECTORY "${_out}")
    add_test(NAME replay.outputs
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--dump;${_out}/dump.csv;--summary-json;${_out}/summary.json;--plot;${_out}/replay.png;${_data}/synthetic-flight.log"
                -DEXPECT_EXIT=0 -DEXPECT_PNG=${_out}/replay.png -P ${_expect})
    add_test(NAME replay.summary_json
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=${CMAKE_COMMAND} "-DARGS=-E;cat;${_out}/summary.json"
                -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=\"frames\": 200,.*\"targets\": 161,.*\"free\": 37,.*\"rejected\": 2,.*\"all-zero frame\": 1"
                -P ${_expect})
    # one filtered and one threshold row per processed frame (198 of 200), 340 values each
    add_test(NAME replay.dump
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=${CMAKE_COMMAND} "-DARGS=-E;cat;${_out}/dump.csv"
                -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=^frame,t_s,row,0,1,2,[0-9,]*,339\n0,0.000,filtered,0,.*\n0,0.000,threshold,6000,.*\n59,1.770,threshold,[0-9,.]*\n61,1.830,filtered,.*\n199,5.970,threshold,6000[0-9,.]*\n$"
                -P ${_expect})
    set_tests_properties(replay.outputs PROPERTIES FIXTURES_SETUP replay_outputs)
    set_tests_properties(replay.summary_json replay.dump PROPERTIES FIXTURES_REQUIRED replay_outputs)
    # "-" reads standard input
    add_test(NAME replay.stdin
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay> -DARGS=-
                -DINPUT=${_data}/synthetic-flight.log -DEXPECT_EXIT=0
                "-DEXPECT_STDOUT=^frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode\n0,0.000,224,3.0184,"
                "-DEXPECT_STDERR=<stdin> \\(log, 340 samples.*frames 200 over 5.97 s"
                -P ${_expect})
    # an empty input is an error, not "frames 0"
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/empty.csv" "")
    add_test(NAME replay.empty_input_is_an_error
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                -DARGS=${CMAKE_CURRENT_BINARY_DIR}/empty.csv -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=empty.csv: no measurement in the input"
                -P ${_expect})
    # a CSV that does not parse says why: another separator, or a log read as a CSV
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/semicolons.csv" "1;2;3\n4;5;6\n")
    add_test(NAME replay.csv_names_the_separator
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--format;amp;--samples;3;--ringdown;1;${CMAKE_CURRENT_BINARY_DIR}/semicolons.csv"
                -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=semicolons.csv:1:[0-9]+: .*separated by ';'"
                -P ${_expect})
    add_test(NAME replay.log_read_as_csv_suggests_format_log
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--format;amp;${_data}/synthetic-flight.log" -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=synthetic-flight.log:[0-9]+:[0-9]+: .*--format log"
                -P ${_expect})
    # 8-bit options show their default as a number in --help (CLI11 would print a character)
    add_test(NAME replay.help_shows_numbers
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay> -DARGS=--help
                -DEXPECT_EXIT=0 "-DEXPECT_STDOUT=--floor-frames [^\n]*=4\n" -P ${_expect})
    add_test(NAME replay.runtime_shape
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--ks;5;--kf;3;--ringdown;25;${_data}/synthetic-flight.log" -DEXPECT_EXIT=0
                "-DEXPECT_STDERR=runtime pipeline: K_s 5, K_f 3, ringdown 25"
                -P ${_expect})
    add_test(NAME replay.adaptive_detector
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--detector;adaptive;${_data}/synthetic-flight.log" -DEXPECT_EXIT=0
                "-DEXPECT_STDERR=adaptive_pipeline.*false-alarm estimate: [0-9]+ isolated.*adaptive: calibrated on I/Q frames at valid frame 10 .*no free-space start.*adaptive: ringdown template .I/Q. learned from [0-9]+ frames, it sinks below 6000 LSB at sample [0-9]+ "
                -P ${_expect})
    add_test(NAME replay.rejects_bad_options
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--ks;6;${_data}/synthetic-flight.log" -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=K_s must be 1..1024 and odd or a power of two"
                -P ${_expect})
    add_test(NAME replay.missing_file
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                -DARGS=${CMAKE_CURRENT_BINARY_DIR}/no-such-file.csv -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=no-such-file.csv"
                -P ${_expect})
    # Malformed input: non-zero exit and the located message file:line:column: reason.
    file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad-amplitudes.csv" "1,2,3\n4,x,6\n")
    add_test(NAME replay.malformed_csv_is_located
        COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                "-DARGS=--format;amp;--samples;3;--ringdown;1;${CMAKE_CURRENT_BINARY_DIR}/bad-amplitudes.csv"
                -DEXPECT_EXIT=nonzero
                "-DEXPECT_STDERR=bad-amplitudes.csv:2:3: "
                -P ${_expect})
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
        # explore: the header of results.csv, the table on stdout, the pictures
        add_test(NAME sim.explore_small
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=explore;--flights;2;--sensor;both;--seed;3;--max-time;20;--out;${_sim_out}"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=Random exploration, ultrasound.*Time / distance until crash"
                    "-DEXPECT_STDERR=wrote .*results.csv"
                    -P ${_expect})
        # a recording of a simulated flight goes through batdeck-replay
        add_test(NAME sim.record_then_replay
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--seconds;1.5;--seed;2;--log;${CMAKE_CURRENT_BINARY_DIR}/sim-flight.log"
                    -DEXPECT_EXIT=0 "-DEXPECT_STDERR=replay it with"
                    -P ${_expect})
        add_test(NAME sim.replay_of_recording
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                    -DARGS=${CMAKE_CURRENT_BINARY_DIR}/sim-flight.log -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=^frame,t_s,index,distance_m,amplitude,v_mps,yaw_dps,status,mode\n0,0.000,"
                    "-DEXPECT_STDERR=frames [0-9]+ over [0-9.]+ s: target"
                    -P ${_expect})
        # record --profile real (issue 11): a real-sensor recording with truth (issue 14),
        # as a version-2 batdeck log and as an amplitude CSV, both read by batdeck-replay
        set(_real_log "${CMAKE_CURRENT_BINARY_DIR}/real-stand.log")
        set(_real_csv "${CMAKE_CURRENT_BINARY_DIR}/real-stand.csv")
        add_test(NAME sim.record_real_log
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--profile;real;--preset;horizontal-2m;--frames;30;--rate;33;--seed;4;--log;${_real_log}"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDERR=real-sensor profile horizontal-2m .*30 frames at 33.0 Hz.*replay it with"
                    -P ${_expect})
        add_test(NAME sim.replay_real_log
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                    -DARGS=${_real_log} -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=^frame,t_s,"
                    "-DEXPECT_STDERR=frames 30 over 0.88 s"
                    -P ${_expect})
        add_test(NAME sim.record_real_amp
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--profile;real;--preset;generic;--floor;3000;--echo-to-floor;2.5;--wall;1.5;--angle;30;--material;glass;--frames;25;--format;amp;--csv;${_real_csv}"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDERR=glass wall at 1.50 m, 30 deg, 25 frames.*truth: .*real-stand.truth.csv"
                    -P ${_expect})
        add_test(NAME sim.replay_real_amp
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-replay>
                    "-DARGS=--format;amp;${_real_csv}" -DEXPECT_EXIT=0
                    "-DEXPECT_STDERR=frames 25 over"
                    -P ${_expect})
        add_test(NAME sim.record_real_flight
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--profile;real;--flight;--frames;20;--rate;10;--seed;3;--log;${CMAKE_CURRENT_BINARY_DIR}/real-flight.log"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDERR=a flight in office, 20 frames at 10.0 Hz"
                    -P ${_expect})
        add_test(NAME sim.record_real_refuses_floor_with_preset
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--profile;real;--preset;circular-2m;--floor;3000;--log;${CMAKE_CURRENT_BINARY_DIR}/never.log"
                    -DEXPECT_EXIT=nonzero
                    "-DEXPECT_STDERR=--floor and --echo-to-floor need --preset generic"
                    -P ${_expect})
        set_tests_properties(sim.record_real_log PROPERTIES FIXTURES_SETUP sim_real_log)
        set_tests_properties(sim.replay_real_log PROPERTIES FIXTURES_REQUIRED sim_real_log)
        set_tests_properties(sim.record_real_amp PROPERTIES FIXTURES_SETUP sim_real_amp)
        set_tests_properties(sim.replay_real_amp PROPERTIES FIXTURES_REQUIRED sim_real_amp)
        set_tests_properties(sim.record_real_log sim.replay_real_log sim.record_real_amp
                             sim.replay_real_amp sim.record_real_flight
                             sim.record_real_refuses_floor_with_preset
            PROPERTIES LABELS sim TIMEOUT 300)
        set_tests_properties(sim.record_then_replay PROPERTIES FIXTURES_SETUP sim_recording)
        set_tests_properties(sim.replay_of_recording PROPERTIES FIXTURES_REQUIRED sim_recording)
        # the bundled office scene file is the built-in office
        add_test(NAME sim.office_scene_file
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=scene;--write;${CMAKE_CURRENT_BINARY_DIR}/office.json"
                    -DEXPECT_EXIT=0
                    -DCOMPARE=${CMAKE_CURRENT_BINARY_DIR}/office.json|${_data}/scenes/office.json
                    -P ${_expect})
        # a scene file with an error: the message names the file and the field
        file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/bad-scene.json"
             "{\"area\": {\"min\": [0, 0], \"max\": [5, 5]}, \"obstacles\": [\n"
             "  {\"name\": \"wall\", \"shape\": \"box\", \"material\": \"concreet\",\n"
             "   \"center\": [1, 1], \"size\": [1, 1], \"z\": [0, 2]}]}\n")
        add_test(NAME sim.scene_error_names_file_and_field
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=explore;--flights;1;--scene;${CMAKE_CURRENT_BINARY_DIR}/bad-scene.json;--out;${_sim_out}"
                    -DEXPECT_EXIT=nonzero
                    "-DEXPECT_STDERR=bad-scene.json: obstacles\\[0\\].material: unknown material"
                    -P ${_expect})
        # the flown paths as CSV beside the pictures
        add_test(NAME sim.paths_csv
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=${CMAKE_COMMAND}
                    "-DARGS=-E;cat;${_sim_out}/paths-us.csv;${_sim_out}/flights/tof-02.csv"
                    -DEXPECT_EXIT=0
                    "-DEXPECT_STDOUT=^flight,t_s,x_m,y_m,yaw_deg,detected_m\n1,0.000,[-0-9.]+,[-0-9.]+,[-0-9.]+,.*\n2,[0-9.]+,.*t_s,x_m,y_m,yaw_deg,detected_m\n0.000,"
                    -P ${_expect})
        set_tests_properties(sim.explore_small PROPERTIES FIXTURES_SETUP sim_explore_small)
        set_tests_properties(sim.paths_csv PROPERTIES FIXTURES_REQUIRED sim_explore_small)
        # output folders are created; the floor plan is drawn (metre axes, scale bar)
        set(_sim_new "${CMAKE_CURRENT_BINARY_DIR}/sim-new-folder")
        file(REMOVE_RECURSE "${_sim_new}")
        add_test(NAME sim.scene_creates_folders
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=scene;--write;${_sim_new}/a/office.json;--png;${_sim_new}/b/office.png"
                    -DEXPECT_EXIT=0 -DEXPECT_PNG=${_sim_new}/b/office.png
                    "-DCOMPARE=${_sim_new}/a/office.json|${_data}/scenes/office.json"
                    -P ${_expect})
        add_test(NAME sim.record_creates_folders
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=record;--seconds;0.3;--log;${_sim_new}/c/d/flight.log"
                    -DEXPECT_EXIT=0 "-DEXPECT_STDERR=replay it with" -P ${_expect})
        # nothing detected reads "—", not "0/N (0.00 m)"
        add_test(NAME sim.characterize_dash_when_nothing_detected
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim>
                    "-DARGS=characterize;--measurements;3;--out;${CMAKE_CURRENT_BINARY_DIR}/sim-char-out"
                    -DEXPECT_EXIT=0 "-DEXPECT_STDOUT=0/3 \\(—\\)"
                    -P ${_expect})
        # 8-bit options print as numbers in every tool's --help
        add_test(NAME sim.help_shows_numbers
            COMMAND ${CMAKE_COMMAND} -DCOMMAND=$<TARGET_FILE:batdeck-sim> "-DARGS=explore;--help"
                    -DEXPECT_EXIT=0 "-DEXPECT_STDOUT=--flights INT:INT in \\[1 - 100000\\]=10"
                    -P ${_expect})
        set_tests_properties(sim.explore_small sim.record_then_replay sim.replay_of_recording
                             sim.office_scene_file sim.scene_error_names_file_and_field
                             sim.paths_csv sim.scene_creates_folders sim.record_creates_folders
                             sim.characterize_dash_when_nothing_detected sim.help_shows_numbers
            PROPERTIES LABELS sim TIMEOUT 300)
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
