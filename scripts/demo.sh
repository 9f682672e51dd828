#!/usr/bin/env bash
# The batdeck demo (Release, build/dev): replays the bundled synthetic flight recording
# (examples/data/synthetic-flight.log, written by batdeck-make-recording) through
# batdeck-replay, i.e. the firmware's sensing loop, reference pipeline and obstacle-avoidance
# controller, and shows what it detected and commanded. The full CSV goes to
# build/dev/demo/replay.csv. Extra arguments go to batdeck-replay (e.g. --ks 5 --kf 3).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
JOBS="${BATDECK_JOBS:-2}"

bash scripts/setup-debian.sh
cmake --preset dev >/dev/null
cmake --build --preset dev --target batdeck-replay batdeck-demo -j "$JOBS"

out=build/dev/demo
mkdir -p "$out"
recording=examples/data/synthetic-flight.log
echo
echo "== batdeck-replay $* $recording"
build/dev/tools/batdeck-replay --plot "$out/replay.png" --summary-json "$out/summary.json" \
    "$@" "$recording" >"$out/replay.csv"
echo
echo "== approaching a wall from 3 m: forward velocity ramps up by 0.05 m/s per measurement"
head -n 6 "$out/replay.csv"
echo "== frame 60 comes back all zero (a dead bus: status all_zero), frame 90 repeats a timestamp"
echo "   (status stale): no distance, and the controller stops forward motion (mode dropout)"
sed -n '60,63p;90,93p' "$out/replay.csv"
echo "== closer than 0.80 m it turns, under 0.40 m it stops and rotates; then free space:"
sed -n '106,118p' "$out/replay.csv"
echo
echo "full output: $out/replay.csv ($(($(wc -l <"$out/replay.csv") - 1)) measurements), its summary"
echo "$out/summary.json and a range-time picture $out/replay.png"

# ------------------------------------------------------------------------------------------------
# Simulator (batdeck-sim): a small run of the paper's office experiment, ultrasound (the paper's
# fixed detector and the adaptive one, on the same flights) vs laser ToF, the sensor
# characterisation, the motor-noise study and the row-of-objects comparison, with the
# pictures and a one-page report in build/dev/demo/sim/report.md. About 20 s on 2 cores once
# built. BATDECK_SIM_FLIGHTS sets the number of flights per sensor (the report's tables use more).
# ------------------------------------------------------------------------------------------------
cmake --build --preset dev --target batdeck-sim -j "$JOBS"
sim_out=build/dev/demo/sim
sim=build/dev/tools/batdeck-sim
flights="${BATDECK_SIM_FLIGHTS:-12}"

# Real sensors: the paper's 6000 LSB lies below their noise (issue 11). A generated recording of
# the real-sensor profile (on-sensor amplitudes, a 4.5k floor, a wall at 2.5 m in view from the
# first frame) with its ground truth, through the fixed chain and the adaptive detector.
echo
echo "== a real sensor's noise: batdeck-sim record --profile real --preset circular-2.5m, then"
echo "   batdeck-replay --detector fixed / adaptive-static, scored against the recording's truth"
"$sim" record --profile real --preset circular-2.5m --frames 110 --format amp \
    --csv "$out/real-wall.csv" >/dev/null 2>&1
for detector in fixed adaptive-static; do
    echo "-- $detector:"
    build/dev/tools/batdeck-replay --format amp --detector "$detector" "$out/real-wall.csv" \
        2>&1 >/dev/null | grep -E "against the ground truth|adaptive rule" | sed 's/^ */   /'
done
echo
echo "== batdeck-sim explore --flights $flights --sensor both --detector both --seed 1 --out $sim_out"
"$sim" explore --flights "$flights" --sensor both --detector both --seed 1 --out "$sim_out"
echo
echo "== batdeck-sim characterize --out $sim_out"
"$sim" characterize --out "$sim_out"
"$sim" noise --out "$sim_out" >/dev/null
"$sim" compare --out "$sim_out" >/dev/null
echo
echo "report: $sim_out/report.md (pictures next to it; flight paths in $sim_out/flights/)"

# Spatial perception (issue 13, docs/spatial.md): the same seeds flown by four sensor
# configurations, firmware SensorArray + ObstaclePicture + DirectionController; the
# comparison table on stdout, the paths side by side in $sim_out/sensors/paths-sensors.png.
sens_flights="${BATDECK_SIM_SENSOR_FLIGHTS:-4}"
echo
echo "== batdeck-sim explore --flights $sens_flights --max-time 90 --sensors us-front us-front+multiranger us-x4 us-x2+tof --out $sim_out/sensors"
"$sim" explore --flights "$sens_flights" --max-time 90 --seed 1 --out "$sim_out/sensors" \
    --sensors us-front us-front+multiranger us-x4 us-x2+tof
