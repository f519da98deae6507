#include "worldmodel/world_model.h"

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

}  // namespace pickplace::worldmodel
