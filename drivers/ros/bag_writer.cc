#include <algorithm>
#include <functional>

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "drivers/ros/bag_recording.h"
#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/pr2_tf.h"
#include "drivers/ros/sim_scans.h"

namespace pickplace::drivers::ros1 {
namespace {

tf2_msgs::TFMessage TfMessage(std::vector<geometry_msgs::TransformStamped> transforms) {
  tf2_msgs::TFMessage m;
  m.transforms = std::move(transforms);
  return m;
}

// Bag messages in time order: collected first, written sorted (stable for equal times).
struct Entry {
  double t;
  std::function<void(rosbag::Bag&, const ::ros::Time&)> write;
};

}  // namespace

BagLaser ParseBagLaser(const std::string& name) {
  if (name == "scans") return BagLaser::kScans;
  if (name == "cloud") return BagLaser::kCloud;
  if (name == "both") return BagLaser::kBoth;
  throw std::invalid_argument("laser in the bag is 'scans', 'cloud' or 'both', not '" + name + "'");
}

std::size_t WriteSimulatedBag(const std::string& path, const SimulatedCapture& capture,
                              BagLaser laser, const BagTopics& topics) {
  capture.stereo.Validate();
  capture.laser_sweep.Validate();
  const double torso = capture.joints.Find("torso_lift_joint").value_or(0.0);
  const std::vector<ScanLine> lines = SweepToScanLines(capture.laser_sweep, torso, capture.laser,
                                                       kSimEpoch_s + capture.sweep_start_s);

  std::vector<Entry> entries;
  std::size_t written_extra = 0;
  const auto add = [&entries](double t, auto fn) { entries.push_back({t, fn}); };
  const double t_start = kSimEpoch_s + capture.sweep_start_s;
  add(t_start, [](rosbag::Bag& bag, const ::ros::Time& t) {
    auto header = boost::make_shared<::ros::M_string>();
    // A given connection header replaces rosbag's own: it must carry the type fields too.
    tf2_msgs::TFMessage msg = TfMessage(Pr2StaticTransforms(t));
    (*header)["type"] = ::ros::message_traits::datatype(msg);
    (*header)["md5sum"] = ::ros::message_traits::md5sum(msg);
    (*header)["message_definition"] = ::ros::message_traits::definition(msg);
    (*header)["latching"] = "1";
    (*header)["callerid"] = "/pickplace_simulate";
    bag.write("/tf_static", t, msg, header);
  });
  for (const auto& line : lines) {
    const double t = line.scan.header.stamp.toSec();
    const pipeline::JointState js = WithJoint(capture.joints, kLaserTiltJoint, line.tilt);
    add(t, [js, &topics](rosbag::Bag& bag, const ::ros::Time& stamp) {
      bag.write(topics.joint_states, stamp, ToJointStateMsg(js, stamp));
      bag.write("/tf", stamp, TfMessage(Pr2DynamicTransforms(js, stamp)));
    });
    if (laser != BagLaser::kCloud) {
      add(t, [&line, &topics](rosbag::Bag& bag, const ::ros::Time& stamp) {
        bag.write(topics.scan, stamp, line.scan);
      });
    }
  }
  if (laser != BagLaser::kScans) {
    worldmodel::PointCloud sweep = capture.laser_sweep;
    sweep.frame_id = kLaserFrame;
    sweep.stamp_s += kSimEpoch_s;
    add(sweep.stamp_s, [sweep, &topics](rosbag::Bag& bag, const ::ros::Time& stamp) {
      bag.write(topics.laser_cloud, stamp, ToPointCloud2(sweep));
    });
  }
  {
    worldmodel::PointCloud stereo = capture.stereo;
    stereo.frame_id = kStereoFrame;
    stereo.stamp_s += kSimEpoch_s;
    const pipeline::JointState js =
        WithJoint(capture.joints, kLaserTiltJoint, lines.empty() ? 0.0 : lines.back().tilt);
    // The last scan line's tf may already hold this time (tf2 rejects repeated stamps).
    const bool new_time =
        lines.empty() || stereo.stamp_s > lines.back().scan.header.stamp.toSec() + 1e-6;
    if (new_time) written_extra = 2;
    add(stereo.stamp_s,
        [stereo, js, new_time, &topics](rosbag::Bag& bag, const ::ros::Time& stamp) {
          if (new_time) {
            bag.write(topics.joint_states, stamp, ToJointStateMsg(js, stamp));
            bag.write("/tf", stamp, TfMessage(Pr2DynamicTransforms(js, stamp)));
          }
          bag.write(topics.stereo, stamp, ToPointCloud2(stereo));
        });
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.t < b.t; });

  try {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (const auto& e : entries) e.write(bag, ToRosTime(e.t));
    bag.close();
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": cannot write the bag: " + e.what());
  }
  // Per scan line: joint state, tf and (with scans) the scan; then the static tf, the assembled
  // sweep (with cloud) and the stereo cloud, with its joint state and tf at a new time.
  return (laser != BagLaser::kCloud ? 3 : 2) * lines.size() + 1 +
         (laser != BagLaser::kScans ? 1 : 0) + 1 + written_extra;
}

}  // namespace pickplace::drivers::ros1
