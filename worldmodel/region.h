#pragma once

#include <string>

#include "worldmodel/oriented_box.h"

namespace pickplace::worldmodel {

/// What a named region is for.
enum class RegionKind { kGoal, kParking, kOther };

/// A named oriented box: a goal location, a parking space, a placement.
struct Region {
  std::string name;
  RegionKind kind = RegionKind::kOther;
  OrientedBox box;
};

/// "goal", "parking", "other".
const char* RegionKindName(RegionKind kind);

}  // namespace pickplace::worldmodel
