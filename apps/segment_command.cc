#include <cstdio>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"
#include "drivers/pcd/pcd_io.h"
#include "segmentation/tabletop_segmenter.h"

namespace pickplace::apps {

int RunSegment(const std::vector<std::string>& args) {
  ArgParser p("segment",
              "Segments any cloud with x, y, z (rgb optional; organized or not) into the table\n"
              "and the objects on it, and writes the same points in the same order with a\n"
              "`label` field: 0 unassigned, 1 table, 2, 3, ... one per object.");
  p.AddPositional("CLOUD", "the input PCD", true);
  p.AddOption("out", "LABELS", "the labelled PCD to write", "labels.pcd");
  p.AddOption("parts", "PARTS",
              "also write the parts (the convex segments before they are joined into objects: a "
              "mug and its handle) as a second labelled PCD");
  p.AddOption("frame", "camera|base",
              "camera: up is found from the dominant plane; base: the cloud's VIEWPOINT puts it in "
              "base_link and up is +z",
              "camera");
  AddProfileOption(p);
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const std::string frame = p.Get("frame");
  if (frame != "camera" && frame != "base") {
    throw UsageError("--frame: expected camera or base, got '" + frame + "'");
  }
  const drivers::PcdContents in = drivers::ReadPcd(p.Get("CLOUD"));
  segmentation::SegmentationParams params =
      ProfileOption(p).runner.perception.segmenter.segmentation;
  if (frame == "base") {
    params.frame = segmentation::WorkFrame::kBase;
    params.table.up = Eigen::Vector3d::UnitZ();
  }
  params.objects.report_parts = p.Has("parts");
  const segmentation::SegmentationResult r = segmentation::Segment(in.cloud, params);
  for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());
  drivers::WriteLabelledPcd(in.cloud, r.labels, p.Get("out"));
  if (p.Has("parts")) {
    drivers::WriteLabelledPcd(in.cloud, r.part_labels.empty() ? r.labels : r.part_labels,
                              p.Get("parts"));
  }
  if (r.status != segmentation::SegmentationStatus::kOk) {
    std::printf("%s: %s; every point is labelled 0\n", p.Get("CLOUD").c_str(),
                segmentation::SegmentationStatusName(r.status).c_str());
    return 1;
  }
  std::printf("%s: table and %zu object%s", p.Get("CLOUD").c_str(), r.objects.size(),
              r.objects.size() == 1 ? "" : "s");
  if (p.Has("parts")) std::printf(" of %zu parts", r.diagnostics.part_count);
  std::printf(" (%.1f ms); wrote %s\n", r.timings.total_ms, p.Get("out").c_str());
  return 0;
}

}  // namespace pickplace::apps
