#pragma once

// The world model as RViz markers. Includes ROS headers: only drivers/ros and its tests include
// this file.

#include <visualization_msgs/MarkerArray.h>

#include "worldmodel/world_model.h"

namespace pickplace::drivers::ros1 {

/// Marker namespaces of WorldMarkers.
inline constexpr const char* kTableNs = "table";
inline constexpr const char* kCabinetNs = "cabinet";
inline constexpr const char* kObjectNs = "objects";
inline constexpr const char* kLabelNs = "labels";

/// The world model as a MarkerArray in base_link: first a DELETEALL (markers of objects that are
/// gone disappear), then the table (CUBE, ns "table", id 0), the cabinet parts (CUBE, ns
/// "cabinet", ids 0..), the objects (CUBE or CYLINDER in their colour, ns "objects", id = the
/// number of the object's id "thingN", else 1000 + its index), and a TEXT_VIEW_FACING label above
/// each (ns "labels", text = the id: "table", "cabinet_left", "thing0"; ids: table 0, cabinet
/// parts 100 + i, objects as in "objects" + 1000).
visualization_msgs::MarkerArray WorldMarkers(const worldmodel::WorldModel& world,
                                             const ros::Time& stamp);

}  // namespace pickplace::drivers::ros1
