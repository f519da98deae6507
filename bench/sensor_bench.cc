// Simulated sensor throughput on the shipped swap scene: one narrow-stereo frame (640 x 480 rays
// plus the right camera's visibility checks) and one tilting-laser sweep.
#include <string>

#include <benchmark/benchmark.h>

#include "drivers/pcd/pcd_io.h"
#include "drivers/sim/simulated_pr2.h"
#include "worldmodel/scene_yaml.h"

namespace {

using pickplace::drivers::sim::SensorSimParams;
using pickplace::drivers::sim::SimulatedPr2;

pickplace::worldmodel::Scene Swap() {
  return pickplace::worldmodel::LoadScene(std::string(PICKPLACE_SOURCE_DIR) +
                                          "/datasets/scenes/swap.yaml");
}

void BM_StereoFrame(benchmark::State& state) {
  SensorSimParams p;
  p.stereo.threads = static_cast<int>(state.range(0));
  SimulatedPr2 robot(Swap(), p, 1);
  std::size_t points = 0;
  for (auto _ : state) {
    auto c = robot.CaptureStereo();
    points = c.cloud.CountFinite();
    benchmark::DoNotOptimize(c);
  }
  state.counters["points"] = static_cast<double>(points);
  state.counters["rays/s"] =
      benchmark::Counter(640.0 * 480.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StereoFrame)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_LaserSweep(benchmark::State& state) {
  SimulatedPr2 robot(Swap(), SensorSimParams{}, 1);
  std::size_t points = 0;
  for (auto _ : state) {
    auto c = robot.CaptureLaserSweep();
    points = c.cloud.size();
    benchmark::DoNotOptimize(c);
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_LaserSweep)->Unit(benchmark::kMillisecond);

void BM_WriteStereoPcd(benchmark::State& state) {
  SimulatedPr2 robot(Swap(), SensorSimParams{}, 1);
  const auto c = robot.CaptureStereo();
  const std::string path = "/tmp/pickplace_sensor_bench_stereo.pcd";
  for (auto _ : state) pickplace::drivers::WritePcd(c.cloud, path);
}
BENCHMARK(BM_WriteStereoPcd)->Unit(benchmark::kMillisecond);

void BM_ReadStereoPcd(benchmark::State& state) {
  SimulatedPr2 robot(Swap(), SensorSimParams{}, 1);
  const std::string path = "/tmp/pickplace_sensor_bench_stereo_read.pcd";
  pickplace::drivers::WritePcd(robot.CaptureStereo().cloud, path);
  for (auto _ : state) benchmark::DoNotOptimize(pickplace::drivers::ReadPcd(path));
}
BENCHMARK(BM_ReadStereoPcd)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
