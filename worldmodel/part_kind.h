#pragma once

namespace pickplace::worldmodel {

/// What part of the world a scene's solid or a world model's cabinet part is. Code that needs a
/// part's role (the shelf an object stands on, a wall) asks this; the part's name ("table_top",
/// "cabinet_shelf0") is for people, files and reports.
enum class PartKind {
  kOther,  ///< not one of the below (solids that tests make)
  kTableTop,
  kTableLeg,
  kCabinetLeft,   ///< the wall at +y
  kCabinetRight,  ///< the wall at -y
  kCabinetTop,
  kCabinetShelf,
  kCabinetBack,
  kObject,
};

}  // namespace pickplace::worldmodel
