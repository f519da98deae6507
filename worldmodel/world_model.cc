#include "worldmodel/world_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pickplace::worldmodel {

std::vector<KnownObject> KnownObjectsOf(const WorldModel& world) {
  std::vector<KnownObject> known;
  if (world.table) known.push_back({"table", KnownKind::kTable, world.table->top, false});
  if (world.cabinet) {
    for (const auto& part : world.cabinet->parts) {
      known.push_back({part.id, KnownKind::kCabinet, part.box, false});
    }
  }
  for (const auto& o : world.objects) {
    known.push_back({o.id, KnownKind::kObject, o.shape(), o.movable});
  }
  return known;
}

std::string SupportUnder(const WorldModel& world, const Region& region) {
  double floor_z = std::numeric_limits<double>::infinity();
  for (const auto& corner : region.box.Corners()) floor_z = std::min(floor_z, corner.z());
  if (world.cabinet) {
    for (const auto& part : world.cabinet->parts) {
      if (part.kind != PartKind::kCabinetShelf) continue;
      const double top = part.box.center().z() + part.box.half_extents().z();
      if (std::abs(top - floor_z) > 0.01) continue;
      Eigen::Vector3d c = region.box.center();
      c.z() = part.box.center().z();
      if (part.box.Contains(c)) return part.id;
    }
  }
  return "table";
}

}  // namespace pickplace::worldmodel
