#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "drivers/ros/bag_check.h"
#include "drivers/ros/bag_recording.h"
#include "drivers/ros/cloud_conversions.h"
#include "drivers/ros/laser_assembly.h"
#include "drivers/ros/pr2_tf.h"

namespace pickplace::drivers::ros1 {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMagic = "#ROSBAG V2.0\n";
constexpr const char* kPointCloud2 = "sensor_msgs/PointCloud2";
constexpr const char* kLaserScan = "sensor_msgs/LaserScan";
constexpr const char* kTfMessage = "tf2_msgs/TFMessage";

// The file's first bytes: a bag of format 2.0 starts with its version line.
void CheckMagic(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw BagError(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  char head[13] = {};
  in.read(head, sizeof head);
  if (in.gcount() < static_cast<std::streamsize>(sizeof head) ||
      std::memcmp(head, kMagic, sizeof head) != 0) {
    if (in.gcount() >= 9 && std::memcmp(head, "#ROSBAG V", 9) == 0) {
      throw BagError(path + ": a rosbag of another format version than 2.0");
    }
    throw BagError(path + ": not a rosbag (the file does not start with '#ROSBAG V2.0')");
  }
}

struct TopicInfo {
  std::string type;
  std::size_t count = 0;
};

std::string TopicList(const std::map<std::string, TopicInfo>& topics) {
  if (topics.empty()) return "the bag has no messages";
  std::string s = "the bag has";
  for (const auto& [name, info] : topics) {
    s += " " + name + " (" + info.type + ", " + std::to_string(info.count) + ")";
  }
  return s;
}

struct StereoMsg {
  worldmodel::PointCloud cloud;
  double stamp_s;
};

// Where the laser comes from: the assembled sweeps, the raw scans, or neither.
struct LaserChoice {
  bool use_cloud = false;
  bool use_scans = false;
};

// The messages a recording is made of, in bag order, with their sensor poses from tf.
struct BagMessages {
  std::vector<Sweep> sweeps;
  std::vector<StereoMsg> stereo;
  std::vector<std::pair<double, pipeline::JointState>> joints;
};

void OpenBag(rosbag::Bag& bag, const std::string& path) {
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": cannot read the bag's index (" + e.what() +
                   "): truncated or not closed by its recorder; 'rosbag reindex' may recover it");
  }
}

// Each topic's type and message count; throws when the bag holds no messages.
std::map<std::string, TopicInfo> ListTopics(rosbag::View& all, const std::string& path) {
  std::map<std::string, TopicInfo> topics;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    topics[c->topic].type = c->datatype;
  }
  if (topics.empty()) {
    throw BagError(path +
                   ": the bag holds no messages (truncated or empty; 'rosbag reindex' "
                   "may recover a truncated bag)");
  }
  for (const rosbag::MessageInstance& m : all) ++topics[m.getTopic()].count;
  return topics;
}

// What a recording cannot do without: stereo clouds, and tf to place them in base_link.
void CheckStereoAndTf(const std::map<std::string, TopicInfo>& topics, const BagTopics& names,
                      const std::string& path) {
  const auto stereo_it = topics.find(names.stereo);
  if (stereo_it == topics.end() || stereo_it->second.count == 0) {
    throw BagError(path + ": no stereo clouds on " + names.stereo + " (" + kPointCloud2 + "); " +
                   TopicList(topics));
  }
  if (stereo_it->second.type != kPointCloud2) {
    throw BagError(path + ": " + names.stereo + " carries " + stereo_it->second.type + ", not " +
                   kPointCloud2);
  }
  const bool has_tf = topics.count("/tf") || topics.count("/tf_static");
  if (!has_tf) {
    throw BagError(path + ": no /tf or /tf_static: the clouds cannot be placed in base_link; " +
                   TopicList(topics));
  }
}

LaserChoice ChooseLaser(const std::map<std::string, TopicInfo>& topics,
                        const BagReadOptions& options) {
  const BagTopics& names = options.topics;
  const auto has_topic = [&](const std::string& t, const char* type) {
    const auto it = topics.find(t);
    return it != topics.end() && it->second.count > 0 && it->second.type == type;
  };
  LaserChoice laser;
  laser.use_cloud = has_topic(names.laser_cloud, kPointCloud2) &&
                    (options.prefer_laser_cloud || !has_topic(names.scan, kLaserScan));
  laser.use_scans = !laser.use_cloud && has_topic(names.scan, kLaserScan);
  return laser;
}

// All of tf first: a recording's transforms may arrive after the data they place.
void ReadTf(rosbag::Bag& bag, tf2::BufferCore& tf) {
  rosbag::View tf_view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
  for (const rosbag::MessageInstance& m : tf_view) {
    if (m.getDataType() != kTfMessage) continue;
    const auto msg = m.instantiate<tf2_msgs::TFMessage>();
    if (!msg) continue;
    const bool is_static = m.getTopic() == "/tf_static";
    for (const auto& t : msg->transforms) tf.setTransform(t, "rosbag", is_static);
  }
}

// The stereo clouds, joint states and laser sweeps (assembled here from scans when the laser
// comes as scans); what was missing but not fatal goes into out.notes, the sweep count into
// out.sweeps.
BagMessages ReadMessages(rosbag::Bag& bag, const tf2::BufferCore& tf, const BagTopics& names,
                         LaserChoice laser, const std::string& path, BagRecording& out) {
  const bool use_cloud = laser.use_cloud;
  const bool use_scans = laser.use_scans;
  SweepAssembler assembler(tf);
  BagMessages messages;
  std::vector<Sweep>& sweeps = messages.sweeps;
  std::vector<StereoMsg>& stereo = messages.stereo;
  std::vector<std::pair<double, pipeline::JointState>>& joints = messages.joints;
  std::vector<std::string> data_topics = {names.stereo, names.joint_states};
  if (use_cloud) data_topics.push_back(names.laser_cloud);
  if (use_scans) data_topics.push_back(names.scan);
  rosbag::View data(bag, rosbag::TopicQuery(data_topics));
  for (const rosbag::MessageInstance& m : data) {
    const std::string& topic = m.getTopic();
    if (topic == names.stereo) {
      const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      if (!msg) continue;
      StereoMsg s{FromPointCloud2(*msg), msg->header.stamp.toSec()};
      std::string err;
      const auto X = LookupPose(tf, kBaseFrame, s.cloud.frame_id, s.stamp_s, &err);
      if (!X) {
        throw BagError(path + ": no transform from " + s.cloud.frame_id + " to base_link for " +
                       names.stereo + " at t = " + std::to_string(s.stamp_s) + " s (" + err + ")");
      }
      s.cloud.X_base_sensor = *X;
      stereo.push_back(std::move(s));
    } else if (topic == names.joint_states && m.getDataType() == "sensor_msgs/JointState") {
      const auto msg = m.instantiate<sensor_msgs::JointState>();
      if (msg) joints.emplace_back(msg->header.stamp.toSec(), FromJointStateMsg(*msg));
    } else if (use_cloud && topic == names.laser_cloud) {
      const auto msg = m.instantiate<sensor_msgs::PointCloud2>();
      if (!msg) continue;
      Sweep sw{FromPointCloud2(*msg), msg->header.stamp.toSec(), msg->header.stamp.toSec(), 0};
      std::string err;
      const auto X = LookupPose(tf, kBaseFrame, sw.cloud.frame_id, sw.start_s, &err);
      if (!X) {
        out.notes.push_back("laser cloud at t = " + std::to_string(sw.start_s) +
                            " s skipped: no transform to base_link (" + err + ")");
        continue;
      }
      sw.cloud.X_base_sensor = *X;
      sweeps.push_back(std::move(sw));
    } else if (use_scans && topic == names.scan) {
      const auto msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg) continue;
      assembler.AddScan(*msg);
      for (auto& sw : assembler.Process()) sweeps.push_back(std::move(sw));
    }
  }
  if (use_scans) {
    for (auto& sw : assembler.Flush()) sweeps.push_back(std::move(sw));
    if (assembler.scans_dropped() > 0) {
      out.notes.push_back(std::to_string(assembler.scans_dropped()) + " of " +
                          std::to_string(assembler.scans_dropped() + assembler.scans_used()) +
                          " laser scans dropped (" + assembler.last_error() + ")");
    }
  }
  out.sweeps = sweeps.size();
  if (out.laser_source.empty()) {
    out.notes.push_back("no laser (" + names.scan + " or " + names.laser_cloud +
                        "): the laser layer is empty");
  } else if (sweeps.empty()) {
    out.notes.push_back(
        "no complete laser sweep on " + out.laser_source +
        (assembler.last_error().empty() ? "" : " (" + assembler.last_error() + ")"));
  }
  return messages;
}

// Frames: each stereo cloud with the newest sweep finished by then (each sweep used once)
// and the newest joint state at or before it.
void AssembleFrames(BagMessages& messages, BagRecording& out) {
  std::vector<Sweep>& sweeps = messages.sweeps;
  std::vector<StereoMsg>& stereo = messages.stereo;
  const std::vector<std::pair<double, pipeline::JointState>>& joints = messages.joints;
  std::size_t next_sweep = 0, next_joint = 0;
  pipeline::JointState current_joints;
  for (auto& s : stereo) {
    pipeline::SensorFrame f;
    std::optional<std::size_t> latest;
    while (next_sweep < sweeps.size() && sweeps[next_sweep].end_s <= s.stamp_s + 1e-9) {
      latest = next_sweep++;
    }
    if (latest) f.laser = std::move(sweeps[*latest].cloud);
    while (next_joint < joints.size() && joints[next_joint].first <= s.stamp_s + 1e-9) {
      current_joints = joints[next_joint++].second;
    }
    f.joints = current_joints;
    f.stamp_s = s.stamp_s;
    f.stereo = std::move(s.cloud);
    out.frames.push_back(std::move(f));
  }
  // A sweep that finished after the last stereo frame still belongs to the recording.
  if (next_sweep < sweeps.size() && !out.frames.empty() && !out.frames.back().laser) {
    out.frames.back().laser = std::move(sweeps.back().cloud);
  }
}

}  // namespace

BagRecording ReadBag(const std::string& path, const BagReadOptions& options) {
  CheckMagic(path);
  CheckBagStructure(path);  // rosbag trusts the file's lengths and offsets
  const BagTopics& names = options.topics;
  BagRecording out;
  try {
    rosbag::Bag bag;
    OpenBag(bag, path);
    rosbag::View all(bag);
    const std::map<std::string, TopicInfo> topics = ListTopics(all, path);
    for (const auto& [name, info] : topics) out.topic_counts[name] = info.count;

    CheckStereoAndTf(topics, names, path);
    const LaserChoice laser = ChooseLaser(topics, options);
    out.laser_source = laser.use_cloud ? names.laser_cloud : laser.use_scans ? names.scan : "";

    // In seconds, not ros::Duration, which throws past 68 years (a corrupt stamp).
    const double duration = all.getEndTime().toSec() - all.getBeginTime().toSec();
    tf2::BufferCore tf(::ros::Duration(std::clamp(duration + 10.0, 10.0, 1.0e9)));
    ReadTf(bag, tf);

    BagMessages messages = ReadMessages(bag, tf, names, laser, path, out);
    AssembleFrames(messages, out);
  } catch (const rosbag::BagException& e) {
    throw BagError(path + ": unreadable bag data (" + e.what() + "): truncated or corrupt");
  } catch (const RosDataError& e) {
    throw BagError(path + ": " + e.what());
  }
  return out;
}

}  // namespace pickplace::drivers::ros1
