#include "drivers/pcd/recording.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "drivers/pcd/pcd_io.h"

namespace pickplace::drivers {
namespace {

namespace fs = std::filesystem;

std::string FrameName(const char* stem, std::size_t i, std::size_t n) {
  if (n == 1) return std::string(stem) + ".pcd";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s_%03zu.pcd", stem, i);
  return buf;
}

template <typename T>
T Get(const YAML::Node& node, const std::string& key, const std::string& where,
      const std::string& expected) {
  const YAML::Node v = node[key];
  if (!v) throw RecordingError(where + ": missing field '" + key + "' (" + expected + ")");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw RecordingError(where + ": field '" + key + "': expected " + expected);
  }
}

}  // namespace

RecordingManifest WriteRecording(const std::string& dir,
                                 const std::vector<pipeline::SensorFrame>& frames,
                                 const std::string& scene_file, std::uint64_t seed) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RecordingError(dir + ": cannot create folder: " + ec.message());
  RecordingManifest m;
  m.scene_file = scene_file;
  m.seed = seed;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    RecordingFrame f;
    f.stereo_file = FrameName("stereo", i, frames.size());
    WritePcd(frames[i].stereo, (fs::path(dir) / f.stereo_file).string());
    if (frames[i].laser) {
      f.laser_file = FrameName("laser", i, frames.size());
      WritePcd(*frames[i].laser, (fs::path(dir) / f.laser_file).string());
    }
    f.stamp_s = frames[i].stamp_s;
    f.joints = frames[i].joints;
    m.frames.push_back(std::move(f));
  }

  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "pickplace-recording";
  out << YAML::Key << "version" << YAML::Value << m.version;
  out << YAML::Key << "generator" << YAML::Value << m.generator;
  if (!m.scene_file.empty()) out << YAML::Key << "scene" << YAML::Value << m.scene_file;
  out << YAML::Key << "seed" << YAML::Value << m.seed;
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : m.frames) {
    out << YAML::BeginMap;
    out << YAML::Key << "stamp" << YAML::Value << f.stamp_s;
    out << YAML::Key << "stereo" << YAML::Value << f.stereo_file;
    if (!f.laser_file.empty()) out << YAML::Key << "laser" << YAML::Value << f.laser_file;
    out << YAML::Key << "joints" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "names" << YAML::Value << YAML::Flow << f.joints.names;
    out << YAML::Key << "positions" << YAML::Value << YAML::Flow << f.joints.positions;
    out << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  const std::string path = (fs::path(dir) / kManifestName).string();
  std::ofstream file(path);
  file << out.c_str() << "\n";
  if (!file) throw RecordingError(path + ": cannot write");
  return m;
}

RecordingManifest ReadManifest(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw RecordingError(path + ": no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw RecordingError(path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw RecordingError(path + ": expected a map at the top level");
  if (Get<std::string>(root, "format", path, "pickplace-recording") != "pickplace-recording") {
    throw RecordingError(path + ": field 'format': expected pickplace-recording");
  }
  RecordingManifest m;
  m.version = Get<int>(root, "version", path, "an integer");
  if (m.version != 1) {
    throw RecordingError(path + ": field 'version': this pickplace reads version 1, got " +
                         std::to_string(m.version));
  }
  if (root["generator"]) m.generator = Get<std::string>(root, "generator", path, "a string");
  if (root["scene"]) m.scene_file = Get<std::string>(root, "scene", path, "a file name");
  if (root["seed"]) m.seed = Get<std::uint64_t>(root, "seed", path, "an unsigned integer");
  const YAML::Node frames = root["frames"];
  if (!frames || !frames.IsSequence() || frames.size() == 0) {
    throw RecordingError(path + ": field 'frames': expected a list of at least one frame");
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string where = path + ": frames[" + std::to_string(i) + "]";
    if (!frames[i].IsMap()) throw RecordingError(where + ": expected a map");
    RecordingFrame f;
    f.stereo_file = Get<std::string>(frames[i], "stereo", where, "a PCD file name");
    if (frames[i]["laser"])
      f.laser_file = Get<std::string>(frames[i], "laser", where, "a PCD file name");
    if (frames[i]["stamp"]) f.stamp_s = Get<double>(frames[i], "stamp", where, "seconds");
    if (const YAML::Node j = frames[i]["joints"]) {
      if (!j.IsMap()) {
        throw RecordingError(where + ".joints: expected a map with 'names' and 'positions'");
      }
      f.joints.names =
          Get<std::vector<std::string>>(j, "names", where + ".joints", "a list of names");
      f.joints.positions =
          Get<std::vector<double>>(j, "positions", where + ".joints", "a list of numbers");
      if (f.joints.names.size() != f.joints.positions.size()) {
        throw RecordingError(where + ".joints: names and positions differ in length");
      }
    }
    m.frames.push_back(std::move(f));
  }
  return m;
}

Recording ReadRecording(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw RecordingError(dir + ": not a recording folder");
  Recording r;
  r.dir = dir;
  r.manifest = ReadManifest((fs::path(dir) / kManifestName).string());
  for (const auto& f : r.manifest.frames) {
    pipeline::SensorFrame frame;
    frame.stereo = ReadPcd((fs::path(dir) / f.stereo_file).string()).cloud;
    frame.stereo.frame_id = "narrow_stereo_optical_frame";
    frame.stereo.stamp_s = f.stamp_s;
    if (!f.laser_file.empty()) {
      frame.laser = ReadPcd((fs::path(dir) / f.laser_file).string()).cloud;
      frame.laser->frame_id = "laser_tilt_mount_link";
    }
    frame.joints = f.joints;
    frame.stamp_s = f.stamp_s;
    r.frames.push_back(std::move(frame));
  }
  return r;
}

}  // namespace pickplace::drivers
