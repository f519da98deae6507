#include "executive/profile.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace pickplace::executive {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ProfileFromYaml(yaml, "test.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ProfileTest, TheDefaultsAreTheParamsStructsDefaults) {
  const Profile p = DefaultProfile();
  EXPECT_EQ(p.runner.perception.collision_map.laser_known_margin_m,
            worldmodel::CollisionMapParams{}.laser_known_margin_m);
  EXPECT_EQ(p.runner.perception.collision_map.laser_known_margin_m, 0.047);
  EXPECT_EQ(p.domain.motion.move.planner, "RRTConnect");
  EXPECT_EQ(p.hpn.max_replans, 5);
  EXPECT_TRUE(p.source.empty());
}

TEST(ProfileTest, AFileOverridesOnlyTheKeysItNames) {
  const Profile p = ProfileFromYaml(R"(
perception:
  collision_map:
    laser_known_margin_m: 0.05
  crop_max: [2.5, 1.5, 2.0]
motion:
  move:
    planner: RRT
  placement_turns_rad: [0.1]
domain:
  strict_in: true
hpn:
  max_replans: 2
)",
                                    "mine.yaml");
  EXPECT_EQ(p.runner.perception.collision_map.laser_known_margin_m, 0.05);
  EXPECT_EQ(p.runner.perception.crop_max, Eigen::Vector3d(2.5, 1.5, 2.0));
  EXPECT_EQ(p.domain.motion.move.planner, "RRT");
  EXPECT_EQ(p.domain.motion.placement_turns_rad, std::vector<double>{0.1});
  EXPECT_TRUE(p.domain.strict_in);
  EXPECT_EQ(p.hpn.max_replans, 2);
  EXPECT_EQ(p.source, "mine.yaml");
  // Untouched keys keep their defaults.
  const Profile d = DefaultProfile();
  EXPECT_EQ(p.runner.perception.collision_map.stereo_voxel_m,
            d.runner.perception.collision_map.stereo_voxel_m);
  EXPECT_EQ(p.domain.motion.move.max_time_s, d.domain.motion.move.max_time_s);
  EXPECT_EQ(p.domain.costs.place, d.domain.costs.place);
}

TEST(ProfileTest, UnknownKeysAndWrongTypesAreRejectedWithTheirPath) {
  EXPECT_NE(ErrorOf("perception:\n  collision_map:\n    laser_known_margin: 0.05\n")
                .find("test.yaml: perception.collision_map.laser_known_margin: unknown key"),
            std::string::npos);
  EXPECT_NE(ErrorOf("planning: {}\n").find("test.yaml: planning: unknown key"), std::string::npos);
  EXPECT_NE(ErrorOf("hpn:\n  max_replans: two\n")
                .find("test.yaml: hpn.max_replans: expected an integer, got 'two'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("hpn:\n  max_replans: 2.5\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf("domain:\n  strict_in: 3\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(ErrorOf("perception:\n  crop_max: [1, 2]\n").find("expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf("perception:\n  collision_map: 0.05\n")
                .find("perception.collision_map: expected a mapping"),
            std::string::npos);
  EXPECT_NE(ErrorOf("motion:\n  noise_band_m: .nan\n").find("expected a finite number"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2]\n").find("expected a mapping of parameter groups"), std::string::npos);
  EXPECT_NE(ErrorOf("hpn: [\n").find("test.yaml: not YAML"), std::string::npos);
  EXPECT_THROW(LoadProfile("/nonexistent/profile.yaml"), std::invalid_argument);
}

TEST(ProfileTest, AnEmptyFileIsTheDefaults) {
  const Profile p = ProfileFromYaml("", "empty.yaml");
  EXPECT_EQ(p.hpn.max_replans, DefaultProfile().hpn.max_replans);
  EXPECT_EQ(p.source, "empty.yaml");
}

TEST(ProfileTest, ThePrintedProfileReadsBackToTheSameValues) {
  Profile p = DefaultProfile();
  p.runner.perception.collision_map.laser_known_margin_m = 0.0512345678901234;
  p.domain.motion.grasps.yaw_offsets_rad = {0.0, 0.3};
  p.domain.parking_avoids_goal_regions = false;
  const std::string yaml = ProfileYaml(p);
  const Profile q = ProfileFromYaml(yaml, "printed.yaml");
  EXPECT_EQ(ProfileYaml(q), yaml);
  EXPECT_EQ(q.runner.perception.collision_map.laser_known_margin_m, 0.0512345678901234);
  EXPECT_EQ(q.domain.motion.grasps.yaw_offsets_rad, (std::vector<double>{0.0, 0.3}));
  EXPECT_FALSE(q.domain.parking_avoids_goal_regions);
}

TEST(ProfileTest, ReportsRecordEveryGroupAndWhereTheProfileCameFrom) {
  JsonWriter j;
  j.BeginObject();
  WriteProfileJson(j, "profile", ProfileFromYaml("hpn: {max_replans: 3}\n", "mine.yaml"));
  j.EndObject();
  const std::string s = j.str();
  for (const char* key : {"\"source\": \"mine.yaml\"", "\"perception\"", "\"collision_map\"",
                          "\"laser_known_margin_m\": 0.047", "\"runner\"", "\"motion\"",
                          "\"domain\"", "\"parking\"", "\"hpn\"", "\"max_replans\": 3"}) {
    EXPECT_NE(s.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace pickplace::executive
