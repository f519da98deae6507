#include "drivers/ros/markers.h"

#include <cctype>
#include <string>

#include <Eigen/Geometry>

namespace pickplace::drivers::ros1 {
namespace {

visualization_msgs::Marker Base(const char* ns, int id, const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = "base_link";
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.frame_locked = true;
  return m;
}

void SetPose(visualization_msgs::Marker& m, const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  m.pose.position.x = X.translation().x();
  m.pose.position.y = X.translation().y();
  m.pose.position.z = X.translation().z();
  m.pose.orientation.x = q.x();
  m.pose.orientation.y = q.y();
  m.pose.orientation.z = q.z();
  m.pose.orientation.w = q.w();
}

void SetColour(visualization_msgs::Marker& m, double r, double g, double b, double a) {
  m.color.r = static_cast<float>(r);
  m.color.g = static_cast<float>(g);
  m.color.b = static_cast<float>(b);
  m.color.a = static_cast<float>(a);
}

visualization_msgs::Marker Box(const char* ns, int id, const worldmodel::OrientedBox& box,
                               const ros::Time& stamp) {
  visualization_msgs::Marker m = Base(ns, id, stamp);
  m.type = visualization_msgs::Marker::CUBE;
  SetPose(m, box.pose());
  m.scale.x = std::max(1e-3, box.size().x());
  m.scale.y = std::max(1e-3, box.size().y());
  m.scale.z = std::max(1e-3, box.size().z());
  return m;
}

visualization_msgs::Marker Label(int id, const std::string& text, const Eigen::Vector3d& p,
                                 const ros::Time& stamp) {
  visualization_msgs::Marker m = Base(kLabelNs, id, stamp);
  m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  m.text = text;
  m.pose.position.x = p.x();
  m.pose.position.y = p.y();
  m.pose.position.z = p.z();
  m.scale.z = 0.04;
  SetColour(m, 1, 1, 1, 1);
  return m;
}

int ObjectMarkerId(const std::string& id, std::size_t index) {
  if (id.size() > 5 && id.compare(0, 5, "thing") == 0) {
    bool digits = true;
    for (std::size_t i = 5; i < id.size(); ++i) digits = digits && std::isdigit(id[i]);
    if (digits && id.size() < 14) return std::stoi(id.substr(5));
  }
  return 1000 + static_cast<int>(index);
}

}  // namespace

visualization_msgs::MarkerArray WorldMarkers(const worldmodel::WorldModel& world,
                                             const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear = Base("", 0, stamp);
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  if (world.table) {
    auto m = Box(kTableNs, 0, world.table->top, stamp);
    SetColour(m, 0.55, 0.40, 0.25, 0.8);
    out.markers.push_back(m);
    out.markers.push_back(
        Label(0, "table", world.table->top.center() + Eigen::Vector3d(0, 0, 0.05), stamp));
  }
  if (world.cabinet) {
    for (std::size_t i = 0; i < world.cabinet->parts.size(); ++i) {
      const auto& part = world.cabinet->parts[i];
      auto m = Box(kCabinetNs, static_cast<int>(i), part.box, stamp);
      SetColour(m, 0.2, 0.7, 0.3, part.measured ? 0.6 : 0.3);
      out.markers.push_back(m);
      out.markers.push_back(Label(100 + static_cast<int>(i), part.id,
                                  part.box.center() + Eigen::Vector3d(0, 0, 0.03), stamp));
    }
  }
  for (std::size_t i = 0; i < world.objects.size(); ++i) {
    const auto& o = world.objects[i];
    const int id = ObjectMarkerId(o.id, i);
    visualization_msgs::Marker m;
    if (o.cylinder) {
      m = Base(kObjectNs, id, stamp);
      m.type = visualization_msgs::Marker::CYLINDER;
      SetPose(m, o.cylinder->pose());
      m.scale.x = m.scale.y = 2 * o.cylinder->radius();
      m.scale.z = o.cylinder->height();
    } else {
      m = Box(kObjectNs, id, o.box, stamp);
    }
    SetColour(m, o.colour.r / 255.0, o.colour.g / 255.0, o.colour.b / 255.0, 0.9);
    out.markers.push_back(m);
    const double top = o.box.center().z() + 0.5 * o.box.size().z();
    out.markers.push_back(Label(1000 + id, o.id,
                                Eigen::Vector3d(o.box.center().x(), o.box.center().y(), top + 0.04),
                                stamp));
  }
  return out;
}

}  // namespace pickplace::drivers::ros1
