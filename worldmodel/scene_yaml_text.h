#pragma once

// Text helpers shared by the scene file's reader (scene_yaml.cc), its validator
// (scene_yaml_validate.cc) and its writer (scene_yaml_write.cc): the paths that name a field in
// messages, the number formats, and the line a field came from. Internal to worldmodel.

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Geometry>

namespace pickplace::worldmodel::scene_yaml {

inline constexpr const char* kPoseExpected = "a pose {xyz: [x, y, z], rpy: [roll, pitch, yaw]}";
inline constexpr const char* kXyzExpected = "3 finite numbers [x, y, z]";
inline constexpr const char* kRpyExpected = "3 finite numbers [roll, pitch, yaw]";
inline constexpr const char* kSizeExpected = "3 positive numbers";
inline constexpr const char* kColourExpected = "3 integers 0..255 [r, g, b]";
inline constexpr const char* kPositiveExpected = "a positive number";

// Where each field of a parsed file was, so that checks made after parsing can name the line.
using MarkMap = std::map<std::string, YAML::Mark>;

/// `path.key`, or `key` at the top level.
std::string Join(const std::string& path, const std::string& key);

/// `path[i]`.
std::string Index(const std::string& path, std::size_t i);

/// Shortest text that reads back to the same double (or `significant_digits` when positive);
/// YAML spellings for the non-finite values.
std::string FormatNumber(double x, int significant_digits = 0);

/// Metres as millimetres with one decimal, "1.0 mm".
std::string FormatMillimetres(double metres);

/// `[x, y, z]` in FormatNumber's spelling.
std::string FormatVector(const Eigen::Vector3d& v);

/// " (line L, column C)", or nothing for a node without a mark.
std::string MarkSuffix(const YAML::Mark& mark);

/// What the user wrote, for "got ..." in messages; quoted scalars keep their quotes because a
/// quoted "0.5" is a string, not a number.
std::string Excerpt(const YAML::Node& node);

/// The keys separated by ", ".
std::string JoinKeys(const std::vector<std::string>& keys);

}  // namespace pickplace::worldmodel::scene_yaml
