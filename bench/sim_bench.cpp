// SPDX-License-Identifier: Apache-2.0
// batdeck-sim: what one simulated flight minute costs on one core (target: <= 1 s).
//
//   SimFlightMinute/us   60 s of flight in the built-in office at 33 Hz (2000 measurements):
//                        the full echo model (every surface, corner, floor multipath, motor
//                        noise, int16 I/Q), hal::SensingLoop with the reference pipeline and
//                        the controller, the flight dynamics and collision checks every 5 ms.
//                        Contacts do not end the flight, so every iteration is a full minute.
//   SimFlightMinute/tof  the same with the VL53L1 model (~64 rays per measurement).
//   SimEchoFrame         one ultrasound measurement: echoes + render, in the office.

#include <benchmark/benchmark.h>

#include <span>
#include <vector>

#include <batdeck/sim/office.hpp>
#include <batdeck/sim/simulator.hpp>

namespace {

void SimFlightMinute(benchmark::State& state) {
    const batdeck::sim::Scene office = batdeck::sim::office_scene();
    batdeck::sim::FlightOptions o;
    o.sensor =
        state.range(0) == 0 ? batdeck::sim::SensorKind::ultrasound : batdeck::sim::SensorKind::tof;
    o.max_time_s = 60.0;
    o.stop_on_crash = false;
    std::uint64_t seed = 1;
    std::size_t measurements = 0;
    for (auto _ : state) {
        o.seed = seed++;
        const batdeck::sim::FlightResult r = batdeck::sim::fly(office, o);
        measurements += r.measurements;
        benchmark::DoNotOptimize(r.distance_m);
    }
    state.counters["measurements"] =
        benchmark::Counter(static_cast<double>(measurements), benchmark::Counter::kIsRate);
    state.SetLabel(state.range(0) == 0 ? "ultrasound, one flight minute"
                                       : "ToF, one flight minute");
}
BENCHMARK(SimFlightMinute)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void SimEchoFrame(benchmark::State& state) {
    const batdeck::sim::Scene office = batdeck::sim::office_scene();
    const batdeck::sim::UltrasoundSensor sensor;
    batdeck::sim::EchoModel model(sensor, office.air);
    batdeck::sim::MotorNoise noise(sensor.noise);
    batdeck::sim::Rng rng(1);
    std::vector<batdeck::IqSample> frame(sensor.samples);
    batdeck::sim::SensorPose pose;
    pose.position = {5.0, 1.5, 0.7};
    double yaw = 0.0;
    for (auto _ : state) {
        pose.yaw = yaw;
        yaw += 0.05;
        model.measure(office, pose, frame, noise, rng);
        benchmark::DoNotOptimize(frame.data());
    }
}
BENCHMARK(SimEchoFrame)->Unit(benchmark::kMicrosecond);

}  // namespace
