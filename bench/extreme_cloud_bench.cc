// Perception on a 5-million-point cloud (issue 7's extreme inputs): the shipped swap stereo frame
// resampled to 2592 x 1944 (a 5-megapixel camera with the same view) plus its laser sweep, through
// Perception::Update as `pickplace process` runs it. Prints the time of each update, what the
// world model found and the process's peak RSS. A plain program:
//   extreme_cloud_bench [--no-thinning] [--updates N]
// --no-thinning raises PerceptionParams::max_stereo_points above the cloud's size, to show what
// the thinning on input saves.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "drivers/pcd/recording.h"
#include "pipeline/cloud_thinning.h"
#include "pipeline/perception.h"

namespace {

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  bool thinning = true;
  int updates = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-thinning") {
      thinning = false;
    } else if (a == "--updates" && i + 1 < argc) {
      updates = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: extreme_cloud_bench [--no-thinning] [--updates N]\n");
      return 2;
    }
  }
  pickplace::pipeline::TuneAllocatorForRepeatedFrames();
  const auto rec = pickplace::drivers::ReadRecording(std::string(PICKPLACE_SOURCE_DIR) +
                                                     "/datasets/recordings/swap");
  pickplace::pipeline::SensorFrame frame;
  frame.stereo = pickplace::pipeline::ResampleOrganized(rec.frames.at(0).stereo, 2592, 1944);
  frame.laser = rec.frames.at(0).laser;
  std::printf("stereo cloud: %u x %u = %zu points (the swap frame resampled); laser %zu points\n",
              frame.stereo.width, frame.stereo.height, frame.stereo.size(),
              frame.laser ? frame.laser->size() : 0);
  const double rss_input = PeakRssMb();
  std::printf("peak RSS with the input built: %.0f MB\n", rss_input);

  pickplace::pipeline::PerceptionParams params;
  if (!thinning) params.max_stereo_points = frame.stereo.size();
  pickplace::pipeline::Perception perception(params);
  pickplace::pipeline::PerceptionResult r;
  for (int i = 0; i < updates; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    r = perception.Update(frame);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("update %d: %.0f ms (crop %.0f, segmentation %.0f, collision map %.0f)\n", i + 1,
                ms, r.timings.crop_ms, r.timings.segmentation_ms, r.timings.collision_map_ms);
  }
  std::printf("thinning: %s, every %zu%s\n", thinning ? "on" : "off", r.stereo_thinning,
              frame.stereo.organized() ? " row and column" : " point");
  std::printf("world: table %s, cabinet %s, %zu objects\n", r.world.table ? "found" : "NOT found",
              r.world.cabinet ? "found" : "NOT found", r.world.objects.size());
  for (const auto& n : r.world.notes) std::printf("note: %s\n", n.c_str());
  const double rss = PeakRssMb();
  std::printf("peak RSS: %.0f MB (%.0f MB above the input's)\n", rss, rss - rss_input);
  return r.world.table ? 0 : 1;
}
