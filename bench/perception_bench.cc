// Perception::Update on the shipped swap recording (stereo + laser, collision map included), one
// thread, file I/O excluded; and the process's peak memory. Target (issue 3): <= 40 ms, < 200 MB.
#include <sys/resource.h>

#include <cstdio>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "drivers/pcd/recording.h"
#include "pipeline/perception.h"

namespace {

void BM_PerceptionUpdateSwap(benchmark::State& state) {
  const auto rec = pickplace::drivers::ReadRecording(std::string(PICKPLACE_SOURCE_DIR) +
                                                     "/datasets/recordings/swap");
  pickplace::pipeline::Perception perception;
  pickplace::pipeline::PerceptionTimings last;
  for (auto _ : state) {
    auto r = perception.Update(rec.frames.at(0));
    last = r.timings;
    benchmark::DoNotOptimize(r);
  }
  state.counters["crop_ms"] = last.crop_ms;
  state.counters["segmentation_ms"] = last.segmentation_ms;
  state.counters["collision_map_ms"] = last.collision_map_ms;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = usage.ru_maxrss / 1024.0;
}
// Repetitions come from --benchmark_repetitions (the roadmap's figures: 9).
BENCHMARK(BM_PerceptionUpdateSwap)->Unit(benchmark::kMillisecond)->ReportAggregatesOnly(true);

}  // namespace

// As the pickplace command runs it (TuneAllocatorForRepeatedFrames); --default-allocator
// measures glibc's defaults instead (every frame's buffers are faulted in again).
int main(int argc, char** argv) {
  bool tune = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--default-allocator") {
      tune = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (tune) pickplace::pipeline::TuneAllocatorForRepeatedFrames();
  std::printf("allocator: %s\n", tune ? "tuned (as the pickplace command runs)" : "glibc defaults");
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
