#include "planning/motion/grasps.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "worldmodel/overlap.h"
#include "worldmodel/robot/pr2_arm.h"

namespace pickplace::planning::motion {
namespace {

Eigen::Matrix3d ToolRotation(double yaw, double pitch) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// Width of the object across the fingers (they close along the tool's y axis).
double WidthAlong(const worldmodel::ObjectModel& object, const Eigen::Vector3d& axis) {
  if (object.cylinder) {
    // A vertical cylinder: its diameter across any horizontal axis, more when tilted.
    const Eigen::Vector3d a = object.cylinder->pose().linear().col(2);
    const double s = std::sqrt(std::max(0.0, 1.0 - std::pow(a.dot(axis), 2)));
    return 2 * object.cylinder->radius() + object.cylinder->height() * (1.0 - s);
  }
  const Eigen::Matrix3d R = object.box.pose().linear();
  return 2 * (R.transpose() * axis).cwiseAbs().dot(object.box.half_extents());
}

std::string Short(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string Name(const std::string& base, double dz, double dyaw) {
  std::ostringstream s;
  s << base;
  if (dz != 0) s << (dz > 0 ? "+" : "") << dz * 100 << "cm";
  if (dyaw != 0) s << " yaw" << (dyaw > 0 ? "+" : "") << dyaw;
  return s.str();
}

}  // namespace

Eigen::Isometry3d ObjectPose(const worldmodel::ObjectModel& object) {
  return object.cylinder ? object.cylinder->pose() : object.box.pose();
}

Eigen::Isometry3d UprightObjectPose(const worldmodel::ObjectModel& object) {
  Eigen::Isometry3d X = ObjectPose(object);
  const Eigen::Vector3d up = X.linear().col(2);
  if (up.z() >= 1.0 - 1e-12) return X;
  X.linear() = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               X.linear();
  return X;
}

std::vector<Grasp> SuggestGrasps(const worldmodel::ObjectModel& object,
                                 const worldmodel::WorldModel& world, const GraspParams& params) {
  const Eigen::Isometry3d X_base_object = ObjectPose(object);
  const Eigen::Vector3d centre = object.box.center();
  const double half_height = object.box.half_extents().z();
  // Boxes: the face-aligned yaw nearest to pointing straight ahead; cylinders: pointing away
  // from the right shoulder (straight ahead for an object in front of it, turned out for one
  // out to the right, where only a turned gripper reaches).
  double base_yaw = 0.0;
  if (object.cylinder && params.round_objects_face_shoulder) {
    const double away = std::atan2(centre.y() - worldmodel::kRightShoulderY, centre.x() + 0.05);
    base_yaw = 0.05 * std::round(away / 0.05);
  }
  if (!object.cylinder) {
    const Eigen::Vector3d ax = object.box.pose().linear().col(0);
    const double yaw = std::atan2(ax.y(), ax.x());
    base_yaw = yaw - (M_PI / 2) * std::round(yaw / (M_PI / 2));
  }
  std::vector<Grasp> grasps;
  const auto add = [&](const std::string& name, double yaw, double pitch, const Eigen::Vector3d& p,
                       double cost) {
    Grasp g;
    g.name = name;
    g.X_base_tool.linear() = ToolRotation(yaw, pitch);
    g.X_base_tool.translation() = p;
    g.width_m = WidthAlong(object, g.X_base_tool.linear().col(1));
    if (g.width_m > params.max_width_m) return;
    g.X_tool_object = g.X_base_tool.inverse() * X_base_object;
    g.cost = cost;
    grasps.push_back(g);
  };
  for (std::size_t pi = 0; pi < params.forward_pitches_rad.size(); ++pi) {
    const double pitch = params.forward_pitches_rad[pi];
    const std::string base = pi == 0 ? "forward" : "forward pitch" + Short(pitch);
    for (double dz : params.height_offsets_m) {
      if (std::abs(dz) >= half_height) continue;
      for (double dyaw : params.yaw_offsets_rad) {
        add(Name(base, dz, dyaw), base_yaw + dyaw, pitch, centre + Eigen::Vector3d(0, 0, dz),
            0.3 * pi + std::abs(dz) / 0.015 * 0.1 + std::abs(dyaw));
      }
    }
  }
  if (!object.cylinder) {
    const double away = std::atan2(centre.y() - worldmodel::kRightShoulderY, centre.x() + 0.05);
    if (std::abs(std::remainder(base_yaw - away, 2 * M_PI)) > params.box_turned_face_min_rad) {
      const double other =
          std::remainder(base_yaw - away, 2 * M_PI) > 0 ? base_yaw - M_PI / 2 : base_yaw + M_PI / 2;
      for (std::size_t pi = 0; pi < params.forward_pitches_rad.size(); ++pi) {
        const double pitch = params.forward_pitches_rad[pi];
        const std::string base = (pi == 0 ? "forward" : "forward pitch" + Short(pitch)) + " face" +
                                 Short(std::round(100 * other) / 100);
        for (double dz : {0.0, 0.015}) {
          if (std::abs(dz) >= half_height) continue;
          for (double dyaw : {0.0, 0.25, -0.25}) {
            add(Name(base, dz, dyaw), other + dyaw, pitch, centre + Eigen::Vector3d(0, 0, dz),
                0.1 + 0.3 * pi + std::abs(dz) / 0.015 * 0.1 + std::abs(dyaw));
          }
        }
      }
    }
  }
  if (params.top_grasps) {
    // Free height above the object: nothing of the table or cabinet in the column above it.
    const double top = centre.z() + half_height;
    worldmodel::OrientedBox column(object.box.pose(), object.box.half_extents());
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = object.box.pose().linear();
    X.translation() = Eigen::Vector3d(centre.x(), centre.y(), top + 0.5 * params.top_clearance_m);
    column = worldmodel::OrientedBox(
        X, Eigen::Vector3d(object.box.half_extents().x(), object.box.half_extents().y(),
                           0.5 * params.top_clearance_m - 1e-3));
    bool clear = true;
    if (world.cabinet) {
      for (const auto& part : world.cabinet->parts) {
        clear =
            clear && !worldmodel::Overlaps(worldmodel::Shape(column), worldmodel::Shape(part.box));
      }
    }
    if (clear) {
      // Tool frame 2 cm below the top, pointing down; fingers across the narrower side.
      const Eigen::Vector3d p(centre.x(), centre.y(), top - std::min(0.02, half_height));
      add("top", base_yaw, M_PI / 2, p, 1.0);
      add("top yaw+1.57", base_yaw + M_PI / 2, M_PI / 2, p, 1.1);
    }
  }
  std::stable_sort(grasps.begin(), grasps.end(),
                   [](const Grasp& a, const Grasp& b) { return a.cost < b.cost; });
  return grasps;
}

}  // namespace pickplace::planning::motion
