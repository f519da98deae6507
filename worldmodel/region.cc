#include "worldmodel/region.h"

namespace pickplace::worldmodel {

const char* RegionKindName(RegionKind kind) {
  switch (kind) {
    case RegionKind::kGoal:
      return "goal";
    case RegionKind::kParking:
      return "parking";
    case RegionKind::kOther:
      return "other";
  }
  return "other";
}

}  // namespace pickplace::worldmodel
