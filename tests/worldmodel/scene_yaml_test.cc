#include "worldmodel/scene_yaml.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "worldmodel/pose.h"

namespace pickplace::worldmodel {
namespace {

namespace fs = std::filesystem;

const std::string kDatasets = PICKPLACE_DATASETS_DIR;
constexpr double kPi = 3.14159265358979323846;

// A valid scene, in pieces so that a case can drop a whole section. The soup can stands on the
// table inside the cabinet's bottom compartment (its bottom exactly on the table top), the box
// in front of it.
const std::string kHeader = "name: test_scene\n";
const std::string kTable =
    "table:\n"
    "  pose: {xyz: [1.02, -0.32, 0.735]}\n"
    "  size: [0.80, 1.20, 0.03]\n";
const std::string kCabinet =
    "cabinet:\n"
    "  pose: {xyz: [0.785, -0.12, 0.75]}\n"
    "  outer_size: [0.33, 0.60, 0.50]\n"
    "  wall_thickness: 0.03\n"
    "  shelf_heights: [0.27]\n";
const std::string kObjects =
    "objects:\n"
    "  - id: thing0\n"
    "    name: soup can\n"
    "    shape: cylinder\n"
    "    radius: 0.033\n"
    "    height: 0.085\n"
    "    pose: {xyz: [0.86, -0.17, 0.7925]}\n"
    "    colour: [190, 35, 30]\n"
    "  - id: thing1\n"
    "    shape: box\n"
    "    size: [0.05, 0.07, 0.075]\n"
    "    pose: {xyz: [0.74, -0.17, 0.7875], rpy: [0, 0, 0.1]}\n"
    "    colour: [30, 60, 190]\n"
    "    movable: false\n";
const std::string kRegions =
    "regions:\n"
    "  - name: loc_back\n"
    "    kind: goal\n"
    "    pose: {xyz: [0.86, -0.17, 0.795]}\n"
    "    size: [0.08, 0.09, 0.09]\n";
const std::string kRobot =
    "robot:\n"
    "  base: {xyz: [0, 0, 0]}\n"
    "  torso: 0.02\n"
    "  head: {pan: -0.2, tilt: 0.6}\n";
const std::string kValid = kHeader + kTable + kCabinet + kObjects + kRegions + kRobot;
const std::string kOrigin = "scenes/test.yaml";

// `text` with the first occurrence of `from` replaced by `to`.
std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test setup: \"" << from << "\" is not in the text";
    return text;
  }
  return text.replace(at, from.size(), to);
}

// The SceneError message `fn` throws; a test failure when it throws nothing or something else.
template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const SceneError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a SceneError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected a SceneError, got none";
  return "";
}

std::string ParseError(const std::string& text) {
  return ErrorOf([&] { ParseScene(text, kOrigin); });
}

void ExpectContains(const std::string& message, const std::vector<std::string>& parts) {
  for (const auto& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "\"" << part << "\" is not in the message: " << message;
  }
}

// One-based line of the first occurrence of `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

std::string TempPath(const std::string& stem) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return (fs::temp_directory_path() / ("scene_yaml_test_" + std::to_string(::getpid()) + "_" +
                                       info->name() + "_" + stem + ".yaml"))
      .string();
}

void ExpectShapesEqual(const Shape& a, const Shape& b) {
  ASSERT_EQ(a.index(), b.index());
  EXPECT_LE(PoseError(PoseOf(a), PoseOf(b)), 1e-9);
  if (const auto* box = std::get_if<OrientedBox>(&a)) {
    EXPECT_EQ(box->half_extents(), std::get<OrientedBox>(b).half_extents());
  } else {
    EXPECT_EQ(std::get<Cylinder>(a).radius(), std::get<Cylinder>(b).radius());
    EXPECT_EQ(std::get<Cylinder>(a).height(), std::get<Cylinder>(b).height());
  }
}

// Every field; poses to 1e-9, the rest exactly.
void ExpectScenesEqual(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_LE(PoseError(a.table.X_world_table, b.table.X_world_table), 1e-9);
  EXPECT_EQ(a.table.size, b.table.size);
  EXPECT_EQ(a.table.leg_width_m, b.table.leg_width_m);
  EXPECT_EQ(a.table.colour, b.table.colour);
  ASSERT_EQ(a.cabinet.has_value(), b.cabinet.has_value());
  if (a.cabinet) {
    EXPECT_LE(PoseError(a.cabinet->X_world_cabinet, b.cabinet->X_world_cabinet), 1e-9);
    EXPECT_EQ(a.cabinet->outer_size, b.cabinet->outer_size);
    EXPECT_EQ(a.cabinet->wall_thickness_m, b.cabinet->wall_thickness_m);
    EXPECT_EQ(a.cabinet->shelf_heights_m, b.cabinet->shelf_heights_m);
    EXPECT_EQ(a.cabinet->has_back, b.cabinet->has_back);
    EXPECT_EQ(a.cabinet->colour, b.cabinet->colour);
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    SCOPED_TRACE("objects[" + std::to_string(i) + "]");
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_EQ(a.objects[i].name, b.objects[i].name);
    ExpectShapesEqual(a.objects[i].shape, b.objects[i].shape);
    EXPECT_EQ(a.objects[i].colour, b.objects[i].colour);
    EXPECT_EQ(a.objects[i].movable, b.objects[i].movable);
  }
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (std::size_t i = 0; i < a.regions.size(); ++i) {
    SCOPED_TRACE("regions[" + std::to_string(i) + "]");
    EXPECT_EQ(a.regions[i].name, b.regions[i].name);
    EXPECT_EQ(a.regions[i].kind, b.regions[i].kind);
    EXPECT_LE(PoseError(a.regions[i].box.pose(), b.regions[i].box.pose()), 1e-9);
    EXPECT_EQ(a.regions[i].box.half_extents(), b.regions[i].box.half_extents());
  }
  EXPECT_LE(PoseError(a.robot.X_world_footprint, b.robot.X_world_footprint), 1e-9);
  EXPECT_EQ(a.robot.torso_m, b.robot.torso_m);
  EXPECT_EQ(a.robot.head_pan, b.robot.head_pan);
  EXPECT_EQ(a.robot.head_tilt, b.robot.head_tilt);
  EXPECT_EQ(a.robot.right_arm, b.robot.right_arm);
  EXPECT_EQ(a.robot.left_arm, b.robot.left_arm);
  EXPECT_EQ(a.robot.right_gripper_m, b.robot.right_gripper_m);
}

// A scene built in code with every field away from its default.
Scene FullScene() {
  Scene s;
  s.name = "full scene";
  s.table.X_world_table = MakePose(1.1, -0.3, 0.7, 0, 0, 0.25);
  s.table.size = {0.9, 1.3, 0.04};
  s.table.leg_width_m = 0.06;
  s.table.colour = {1, 2, 3};
  const double top = 0.72;
  CabinetSpec cabinet;
  cabinet.X_world_cabinet = MakePose(0.95, -0.1, top, 0, 0, 0.25);
  cabinet.outer_size = {0.35, 0.62, 0.55};
  cabinet.wall_thickness_m = 0.025;
  cabinet.shelf_heights_m = {0.2, 0.1 + 0.2};  // 0.30000000000000004 must survive
  cabinet.has_back = true;
  cabinet.colour = {255, 0, 128};
  s.cabinet = cabinet;
  // A cylinder standing on the table inside the cabinet, a box tilted on the floor-free strip.
  const Eigen::Isometry3d X_world_cabinet = cabinet.X_world_cabinet;
  s.objects.push_back(SceneObject{"can",
                                  "soup can",
                                  Cylinder(X_world_cabinet * MakePose(0.0, 0.0, 0.05), 0.03, 0.1),
                                  {200, 40, 30},
                                  true});
  s.objects.push_back(
      SceneObject{"box_1",
                  "tilted box",
                  OrientedBox(MakePose(Eigen::Vector3d(1.2, -0.8, top + 0.2), {0.3, -0.4, 2.9}),
                              {0.02, 0.03, 0.04}),
                  {0, 0, 255},
                  false});
  s.regions.push_back(
      Region{"goal region", RegionKind::kGoal,
             OrientedBox(MakePose(1.0, -0.1, 0.8, 0, 0, 0.25), {0.04, 0.05, 0.06})});
  s.regions.push_back(
      Region{"park", RegionKind::kParking,
             OrientedBox(MakePose(Eigen::Vector3d(1.3, -0.7, 0.8), {0.5, kPi / 2 - 1e-7, -0.3}),
                         {0.05, 0.05, 0.05})});
  s.regions.push_back(
      Region{"lock", RegionKind::kOther,
             OrientedBox(MakePose(Eigen::Vector3d(1.3, -0.6, 0.8), {0.7, -kPi / 2, 0.2}),
                         {0.01, 0.02, 0.03})});
  s.robot.X_world_footprint = MakePose(-0.1, 0.2, 0.0, 0, 0, -0.3);
  s.robot.torso_m = 0.1234567890123;
  s.robot.head_pan = -0.2;
  s.robot.head_tilt = 0.6;
  s.robot.right_arm = {-0.023, 1.1072, -1.5566, -2.124, 12.5, -1.8417, -7.0};
  s.robot.left_arm = {0.06, 1.25, 1.79, -1.68, -1.73, -0.1, -0.09};
  s.robot.right_gripper_m = 0.08;
  return s;
}

TEST(SceneYamlTest, FullSceneRoundTripsThroughText) {
  const Scene scene = FullScene();
  ValidateScene(scene, "FullScene()");
  const std::string text = SceneToYaml(scene);
  ExpectScenesEqual(scene, ParseScene(text, "round trip"));
}

TEST(SceneYamlTest, RewritingParsedTextReproducesIt) {
  Scene scene = FullScene();
  // Near gimbal lock roll and yaw are ill-conditioned, so the text of those two regions (pitch at
  // and 1e-7 short of pi/2) may change in its last digits (the pose does not, see above).
  scene.regions.erase(
      std::remove_if(scene.regions.begin(), scene.regions.end(),
                     [](const Region& r) { return r.name == "lock" || r.name == "park"; }),
      scene.regions.end());
  const std::string text = SceneToYaml(scene);
  EXPECT_EQ(SceneToYaml(ParseScene(text, "round trip")), text);
}

TEST(SceneYamlTest, FullSceneRoundTripsThroughFile) {
  const Scene scene = FullScene();
  const std::string path = TempPath("full");
  SaveScene(scene, path);
  const Scene loaded = LoadScene(path);
  fs::remove(path);
  ExpectScenesEqual(scene, loaded);
}

TEST(SceneYamlTest, ParsesEveryFieldAsWritten) {
  const Scene s = ParseScene(kValid, kOrigin);
  EXPECT_EQ(s.name, "test_scene");
  EXPECT_EQ(s.table.X_world_table.translation(), Eigen::Vector3d(1.02, -0.32, 0.735));
  EXPECT_TRUE(s.table.X_world_table.linear().isIdentity(0.0));
  EXPECT_EQ(s.table.size, Eigen::Vector3d(0.8, 1.2, 0.03));
  ASSERT_TRUE(s.cabinet.has_value());
  EXPECT_EQ(s.cabinet->outer_size, Eigen::Vector3d(0.33, 0.6, 0.5));
  EXPECT_EQ(s.cabinet->wall_thickness_m, 0.03);
  EXPECT_EQ(s.cabinet->shelf_heights_m, std::vector<double>{0.27});
  ASSERT_EQ(s.objects.size(), 2u);
  const auto& can = std::get<Cylinder>(s.objects[0].shape);
  EXPECT_EQ(can.radius(), 0.033);
  EXPECT_EQ(can.height(), 0.085);
  EXPECT_EQ(can.center(), Eigen::Vector3d(0.86, -0.17, 0.7925));
  EXPECT_EQ(s.objects[0].name, "soup can");
  EXPECT_EQ(s.objects[0].colour, (Rgb{190, 35, 30}));
  const auto& box = std::get<OrientedBox>(s.objects[1].shape);
  EXPECT_EQ(box.size(), Eigen::Vector3d(0.05, 0.07, 0.075));
  // rpy [0, 0, 0.1]: the box's x axis turned 0.1 rad towards +y.
  EXPECT_NEAR(box.pose().linear()(0, 0), std::cos(0.1), 1e-15);
  EXPECT_NEAR(box.pose().linear()(1, 0), std::sin(0.1), 1e-15);
  EXPECT_EQ(s.objects[1].name, "thing1");  // defaults to the id
  EXPECT_FALSE(s.objects[1].movable);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].kind, RegionKind::kGoal);
  EXPECT_EQ(s.regions[0].box.half_extents(), Eigen::Vector3d(0.04, 0.045, 0.045));
  EXPECT_EQ(s.robot.torso_m, 0.02);
  EXPECT_EQ(s.robot.head_pan, -0.2);
  EXPECT_EQ(s.robot.head_tilt, 0.6);
}

TEST(SceneYamlTest, OptionalFieldsTakeTheirDefaults) {
  const Scene s = ParseScene(kHeader + kTable + "objects: []\n" + kRobot, kOrigin);
  const TableSpec default_table;
  EXPECT_EQ(s.table.leg_width_m, 0.05);
  EXPECT_EQ(s.table.colour, default_table.colour);
  EXPECT_FALSE(s.cabinet.has_value());
  EXPECT_TRUE(s.objects.empty());
  EXPECT_TRUE(s.regions.empty());
  for (double q : s.robot.right_arm) EXPECT_EQ(q, 0.0);
  for (double q : s.robot.left_arm) EXPECT_EQ(q, 0.0);
  EXPECT_EQ(s.robot.right_gripper_m, 0.0);

  const Scene with_region = ParseScene(Edit(kValid, "    kind: goal\n", ""), kOrigin);
  EXPECT_EQ(with_region.regions[0].kind, RegionKind::kOther);
  EXPECT_TRUE(with_region.objects[0].movable);
  ASSERT_TRUE(with_region.cabinet.has_value());
  EXPECT_FALSE(with_region.cabinet->has_back);
  EXPECT_EQ(with_region.cabinet->colour, CabinetSpec{}.colour);
}

// ---------------------------------------------------------------------------------------------
// Malformed input: each case is one edit of kValid; the message must name the origin, the field
// and what was expected.

struct BadCase {
  std::string name;
  std::string from;
  std::string to;
  std::vector<std::string> expected;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class SceneYamlBadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneYamlBadInputTest, ThrowsNamingFieldAndExpectation) {
  const BadCase& c = GetParam();
  const std::string message = ParseError(Edit(kValid, c.from, c.to));
  EXPECT_EQ(message.rfind(kOrigin + ": ", 0), 0u) << message;
  ExpectContains(message, c.expected);
}

const std::string kBoxPose = "pose: {xyz: [0.74, -0.17, 0.7875], rpy: [0, 0, 0.1]}";
const std::string kHeadLine = "  head: {pan: -0.2, tilt: 0.6}\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneYamlBadInputTest,
    ::testing::Values(
        // Missing fields.
        BadCase{"MissingName", kHeader, "", {"name: missing", "expected a non-empty scene name"}},
        BadCase{"MissingTableSize",
                "  size: [0.80, 1.20, 0.03]\n",
                "",
                {"table.size: missing", "expected 3 positive numbers"}},
        BadCase{"MissingTablePose",
                "  pose: {xyz: [1.02, -0.32, 0.735]}\n",
                "",
                {"table.pose: missing", "expected a pose"}},
        BadCase{"MissingTable", kTable, "", {"table: missing", "expected a map"}},
        BadCase{"MissingObjects", kObjects, "", {"objects: missing", "expected a list of objects"}},
        BadCase{"MissingRobot", kRobot, "", {"robot: missing"}},
        BadCase{"MissingRobotBase", "  base: {xyz: [0, 0, 0]}\n", "", {"robot.base: missing"}},
        BadCase{"MissingRobotTorso", "  torso: 0.02\n", "", {"robot.torso: missing"}},
        BadCase{"MissingRobotHead", kHeadLine, "", {"robot.head: missing", "{pan, tilt}"}},
        BadCase{"MissingHeadTilt", ", tilt: 0.6", "", {"robot.head", "tilt: missing"}},
        BadCase{"MissingXyz",
                "pose: {xyz: [0.86, -0.17, 0.795]}",
                "pose: {rpy: [0, 0, 0]}",
                {"regions[0].pose.xyz: missing", "expected 3 finite numbers"}},
        BadCase{"MissingShape",
                "    shape: cylinder\n",
                "",
                {"objects[0].shape: missing", "expected box or cylinder"}},
        BadCase{"MissingRadius", "    radius: 0.033\n", "", {"objects[0].radius: missing"}},
        BadCase{"MissingBoxSize",
                "    size: [0.05, 0.07, 0.075]\n",
                "",
                {"objects[1].size: missing", "expected 3 positive numbers"}},
        BadCase{"MissingObjectColour",
                "    colour: [190, 35, 30]\n",
                "",
                {"objects[0].colour: missing", "expected 3 integers 0..255"}},
        BadCase{"MissingWallThickness",
                "  wall_thickness: 0.03\n",
                "",
                {"cabinet.wall_thickness: missing"}},
        // Unknown and repeated keys.
        BadCase{"MisspeltTableKey",
                "  size: [0.80, 1.20, 0.03]\n",
                "  size: [0.80, 1.20, 0.03]\n  colur: [1, 2, 3]\n",
                {"table.colur: unknown key", "expected one of pose, size, leg_width, colour"}},
        BadCase{"UnknownTopLevelKey",
                kHeader,
                kHeader + "robots: {}\n",
                {"robots: unknown key", "name, table, cabinet, objects, regions, robot"}},
        BadCase{"UnknownPoseKey",
                "pose: {xyz: [1.02, -0.32, 0.735]}",
                "pose: {xyz: [1.02, -0.32, 0.735], rot: [0, 0, 0]}",
                {"table.pose.rot: unknown key", "xyz, rpy"}},
        BadCase{"RadiusOnABox",
                "    size: [0.05, 0.07, 0.075]\n",
                "    size: [0.05, 0.07, 0.075]\n    radius: 0.1\n",
                {"objects[1].radius: unknown key", "in a box"}},
        BadCase{"KeyGivenTwice",
                "  torso: 0.02\n",
                "  torso: 0.02\n  torso: 0.03\n",
                {"robot.torso: given twice"}},
        // Wrong types.
        BadCase{"WordForNumber",
                "radius: 0.033",
                "radius: thick",
                {"objects[0].radius: expected a positive number, got thick"}},
        BadCase{"QuotedNumber",
                "radius: 0.033",
                "radius: \"0.033\"",
                {"objects[0].radius: expected a positive number, got \"0.033\""}},
        BadCase{"MapForList",
                "size: [0.80, 1.20, 0.03]",
                "size: {x: 0.8}",
                {"table.size: expected 3 positive numbers, got {x: 0.8}"}},
        BadCase{"ListForMap",
                "pose: {xyz: [1.02, -0.32, 0.735]}",
                "pose: [1.02, -0.32, 0.735]",
                {"table.pose: expected a pose {xyz: [x, y, z]", "got [1.02, -0.32, 0.735]"}},
        BadCase{"ShortList",
                "size: [0.05, 0.07, 0.075]",
                "size: [0.05, 0.07]",
                {"objects[1].size: expected 3 positive numbers, got [0.05, 0.07]"}},
        BadCase{"LongRpy",
                "rpy: [0, 0, 0.1]",
                "rpy: [0, 0, 0.1, 0]",
                {"objects[1].pose.rpy: expected 3 finite numbers [roll, pitch, yaw]"}},
        BadCase{"ObjectsAMap",
                kObjects,
                "objects: {thing0: 1}\n",
                {"objects: expected a list of objects", "got {thing0: 1}"}},
        BadCase{"ObjectAList",
                kObjects,
                "objects:\n  - [1, 2]\n",
                {"objects[0]: expected an object", "got [1, 2]"}},
        BadCase{"BoolNotBool",
                "movable: false",
                "movable: maybe",
                {"objects[1].movable: expected true or false, got maybe"}},
        BadCase{"HeadAList",
                kHeadLine,
                "  head: [0, 0]\n",
                {"robot.head: expected a map {pan, tilt}, got [0, 0]"}},
        BadCase{"ArmTooShort",
                kHeadLine,
                kHeadLine + "  right_arm: [0, 0, 0, 0, 0, 0]\n",
                {"robot.right_arm: expected 7 finite numbers"}},
        // Non-finite numbers.
        BadCase{"NanPosition",
                "xyz: [0.86, -0.17, 0.7925]",
                "xyz: [0.86, .nan, 0.7925]",
                {"objects[0].pose.xyz: expected 3 finite numbers", "got [0.86, .nan, 0.7925]"}},
        BadCase{"InfiniteRadius",
                "radius: 0.033",
                "radius: .inf",
                {"objects[0].radius: expected a positive number, got .inf"}},
        BadCase{
            "NanTorso", "torso: 0.02", "torso: .nan", {"robot.torso: expected a finite number"}},
        // Sizes and thicknesses.
        BadCase{"NegativeBoxSize",
                "size: [0.05, 0.07, 0.075]",
                "size: [0.05, -0.07, 0.075]",
                {"objects[1].size: expected 3 positive numbers, got [0.05, -0.07, 0.075]"}},
        BadCase{"ZeroTableThickness",
                "size: [0.80, 1.20, 0.03]",
                "size: [0.80, 1.20, 0]",
                {"table.size: expected 3 positive numbers"}},
        BadCase{"ZeroRadius",
                "radius: 0.033",
                "radius: 0",
                {"objects[0].radius: expected a positive number, got 0"}},
        BadCase{"NegativeHeight",
                "height: 0.085",
                "height: -0.085",
                {"objects[0].height: expected a positive number, got -0.085"}},
        BadCase{"ZeroWallThickness",
                "wall_thickness: 0.03",
                "wall_thickness: 0",
                {"cabinet.wall_thickness: expected a positive number, got 0"}},
        BadCase{"NegativeRegionSize",
                "size: [0.08, 0.09, 0.09]",
                "size: [0.08, 0.09, -0.09]",
                {"regions[0].size: expected 3 positive numbers"}},
        BadCase{"ZeroLegWidth",
                "  size: [0.80, 1.20, 0.03]\n",
                "  size: [0.80, 1.20, 0.03]\n  leg_width: 0\n",
                {"table.leg_width: expected a positive number, got 0"}},
        BadCase{"LegWiderThanTable",
                "  size: [0.80, 1.20, 0.03]\n",
                "  size: [0.80, 1.20, 0.03]\n  leg_width: 0.9\n",
                {"table.leg_width: expected a leg width that fits under the top", "got 0.9"}},
        BadCase{"TableBelowFloor",
                "xyz: [1.02, -0.32, 0.735]",
                "xyz: [1.02, -0.32, 0.01]",
                {"table.pose.xyz: expected the top's underside above the floor"}},
        BadCase{"TableNotLevel",
                "pose: {xyz: [1.02, -0.32, 0.735]}",
                "pose: {xyz: [1.02, -0.32, 0.735], rpy: [0.1, 0, 0]}",
                {"table.pose.rpy: expected a level table top"}},
        BadCase{"CabinetWallsTooThick",
                "wall_thickness: 0.03",
                "wall_thickness: 0.31",
                {"cabinet.wall_thickness: expected walls that leave room inside", "got 0.31"}},
        BadCase{"ShelfAboveTheTop",
                "shelf_heights: [0.27]",
                "shelf_heights: [0.27, 0.6]",
                {"cabinet.shelf_heights[1]: expected a shelf top between", "got 0.6"}},
        BadCase{"ShelfNotANumber",
                "shelf_heights: [0.27]",
                "shelf_heights: [high]",
                {"cabinet.shelf_heights[0]: expected a finite number, got high"}},
        // Colours.
        BadCase{"ColourAbove255",
                "colour: [190, 35, 30]",
                "colour: [256, 35, 30]",
                {"objects[0].colour: expected 3 integers 0..255", "got [256, 35, 30]"}},
        BadCase{"NegativeColour",
                "colour: [190, 35, 30]",
                "colour: [190, -1, 30]",
                {"objects[0].colour: expected 3 integers 0..255"}},
        BadCase{"FractionalColour",
                "colour: [190, 35, 30]",
                "colour: [0.5, 0.1, 0.1]",
                {"objects[0].colour: expected 3 integers 0..255"}},
        // Enumerations.
        BadCase{"UnknownShape",
                "shape: cylinder",
                "shape: sphere",
                {"objects[0].shape: expected box or cylinder, got sphere"}},
        BadCase{"UnknownRegionKind",
                "kind: goal",
                "kind: target",
                {"regions[0].kind: expected goal, parking or other, got target"}},
        // Identities.
        BadCase{"DuplicateObjectId",
                "id: thing1",
                "id: thing0",
                {"objects[1].id: expected a unique id", "objects[0]"}},
        BadCase{"DuplicateRegionName",
                kRegions,
                kRegions + "  - name: loc_back\n    pose: {xyz: [0, 0, 1]}\n    size: [1, 1, 1]\n",
                {"regions[1].name: expected a unique name", "regions[0]"}},
        BadCase{"EmptyId", "id: thing0", "id: \"\"", {"objects[0].id: expected a non-empty id"}},
        BadCase{"NullId", "id: thing0", "id:", {"objects[0].id: expected a non-empty id"}},
        BadCase{"IdOfATablePart",
                "id: thing0",
                "id: table_top",
                {"objects[0].id: expected an id that no table or cabinet part uses"}},
        BadCase{"EmptySceneName", kHeader, "name: \"\"\n", {"name: expected a non-empty"}},
        // Joint limits.
        BadCase{"TorsoTooHigh",
                "torso: 0.02",
                "torso: 0.5",
                {"robot.torso: expected torso_lift_joint", "0 .. 0.33", "got 0.5"}},
        BadCase{"TorsoNegative", "torso: 0.02", "torso: -0.01", {"robot.torso", "got -0.01"}},
        BadCase{"HeadPanBeyondLimit",
                "pan: -0.2",
                "pan: -3.1",
                {"robot.head.pan: expected head_pan_joint", "-3.007 .. 3.007"}},
        BadCase{"HeadTiltBeyondLimit",
                "tilt: 0.6",
                "tilt: -0.6",
                {"robot.head.tilt: expected head_tilt_joint", "-0.471238 .. 1.39626"}},
        BadCase{"RightElbowBackwards",
                kHeadLine,
                kHeadLine + "  right_arm: [0, 0, 0, 0.5, 0, 0, 0]\n",
                {"robot.right_arm[3]: expected r_elbow_flex_joint", "-2.3213 .. 0", "got 0.5"}},
        BadCase{"LeftPanBeyondLimit",
                kHeadLine,
                kHeadLine + "  left_arm: [-1.0, 0, 0, 0, 0, 0, 0]\n",
                {"robot.left_arm[0]: expected l_shoulder_pan_joint", "-0.7146 .. 2.2854"}},
        BadCase{"GripperTooWide",
                kHeadLine,
                kHeadLine + "  right_gripper: 0.1\n",
                {"robot.right_gripper: expected", "0 .. 0.09", "got 0.1"}},
        BadCase{"GripperNegative",
                kHeadLine,
                kHeadLine + "  right_gripper: -0.01\n",
                {"robot.right_gripper", "got -0.01"}},
        // Interpenetration: 5 mm is rejected, naming both solids.
        BadCase{
            "BoxIntoCan",
            kBoxPose,
            "pose: {xyz: [0.807, -0.17, 0.7875]}",
            {"objects[1].pose: expected thing1 not to interpenetrate thing0 by more than 1.0 mm",
             "got about 5.0 mm of overlap"}},
        BadCase{"CanIntoTable",
                "xyz: [0.86, -0.17, 0.7925]",
                "xyz: [0.86, -0.17, 0.7875]",
                {"objects[0].pose: expected thing0 not to interpenetrate table_top",
                 "got about 5.0 mm"}},
        BadCase{"BoxIntoShelf",
                kBoxPose,
                "pose: {xyz: [0.74, -0.17, 1.0525]}",
                {"objects[1].pose: expected thing1 not to interpenetrate cabinet_shelf0",
                 "got about 5.0 mm"}},
        BadCase{"CanIntoRightWall",
                "xyz: [0.86, -0.17, 0.7925]",
                "xyz: [0.86, -0.362, 0.7925]",
                {"objects[0].pose: expected thing0 not to interpenetrate cabinet_right"}},
        BadCase{"CabinetSunkIntoTable",
                "pose: {xyz: [0.785, -0.12, 0.75]}",
                "pose: {xyz: [0.785, -0.12, 0.745]}",
                {"cabinet.pose: expected cabinet_", "not to interpenetrate table_top"}},
        BadCase{"BoxInsideBox",
                "    movable: false\n",
                "    movable: false\n  - id: inner\n    shape: box\n    size: [0.01, 0.01, 0.01]\n"
                "    pose: {xyz: [0.74, -0.17, 0.7875]}\n    colour: [0, 0, 0]\n",
                {"objects[2].pose: expected inner not to interpenetrate thing1",
                 "one solid inside the other"}}),
    [](const ::testing::TestParamInfo<BadCase>& case_info) { return case_info.param.name; });

TEST(SceneYamlTest, ParseErrorsGiveTheLine) {
  const std::string text = Edit(kValid, "size: [0.05, 0.07, 0.075]", "size: [0.05, -0.07, 0.075]");
  const int line = LineOf(text, "size: [0.05, -0.07");
  ExpectContains(ParseError(text), {"(line " + std::to_string(line) + ","});
  // Checks made after parsing find the line too.
  const std::string torso = Edit(kValid, "torso: 0.02", "torso: 0.5");
  ExpectContains(ParseError(torso), {"(line " + std::to_string(LineOf(torso, "torso:")) + ","});
}

TEST(SceneYamlTest, YamlSyntaxErrorGivesLineAndColumn) {
  const std::string message =
      ParseError(Edit(kValid, "size: [0.05, 0.07, 0.075]", "size: [0.05, 0.07, 0.075"));
  ExpectContains(message, {kOrigin + ": YAML syntax error at line ", ", column "});
}

TEST(SceneYamlTest, TopLevelMustBeAMap) {
  ExpectContains(ParseError("- name: a\n- name: b\n"),
                 {kOrigin + ": top level: expected a map", "got [{name: a}, {name: b}]"});
  ExpectContains(ParseError("just words\n"), {"top level: expected a map", "got just words"});
  ExpectContains(ParseError(""), {kOrigin + ": top level", "got an empty document"});
  ExpectContains(ParseError("# only a comment\n"), {"got an empty document"});
}

TEST(SceneYamlTest, EmptyObjectListIsValid) {
  const Scene s = ParseScene(Edit(kValid, kObjects, "objects: []\n"), kOrigin);
  EXPECT_TRUE(s.objects.empty());
}

TEST(SceneYamlTest, RestingContactIsAccepted) {
  // The can stands exactly on the table (kValid); here a box also stands on the shelf, another
  // touches the first side by side, one sits on top of it, and the can touches the right wall.
  std::string text = Edit(kValid, "xyz: [0.86, -0.17, 0.7925]", "xyz: [0.86, -0.357, 0.7925]");
  text = Edit(text, kBoxPose, "pose: {xyz: [0.74, -0.17, 0.7875]}");
  text = Edit(text, "    movable: false\n",
              "    movable: false\n"
              "  - id: beside\n    shape: box\n    size: [0.05, 0.07, 0.075]\n"
              "    pose: {xyz: [0.74, -0.10, 0.7875]}\n    colour: [1, 1, 1]\n"
              "  - id: on_top\n    shape: box\n    size: [0.05, 0.07, 0.075]\n"
              "    pose: {xyz: [0.74, -0.17, 0.8625]}\n    colour: [1, 1, 1]\n"
              "  - id: on_shelf\n    shape: box\n    size: [0.05, 0.07, 0.075]\n"
              "    pose: {xyz: [0.74, -0.17, 1.0575]}\n    colour: [1, 1, 1]\n");
  const Scene s = ParseScene(text, kOrigin);
  EXPECT_EQ(s.objects.size(), 5u);
}

TEST(SceneYamlTest, InterpenetrationThresholdIsOneMillimetre) {
  // The box's +x face against the can's -x side (x = 0.827): 0.9 mm in passes, 1.1 mm fails.
  EXPECT_NO_THROW(
      ParseScene(Edit(kValid, kBoxPose, "pose: {xyz: [0.8029, -0.17, 0.7875]}"), kOrigin));
  ExpectContains(ParseError(Edit(kValid, kBoxPose, "pose: {xyz: [0.8031, -0.17, 0.7875]}")),
                 {"objects[1].pose", "thing1", "thing0"});
}

TEST(SceneYamlTest, ContinuousJointsAreUnlimited) {
  const Scene s = ParseScene(
      Edit(kValid, kHeadLine, kHeadLine + "  right_arm: [0, 0, 0, 0, 40.0, 0, -40.0]\n"), kOrigin);
  EXPECT_EQ(s.robot.right_arm[4], 40.0);
  EXPECT_EQ(s.robot.right_arm[6], -40.0);
}

TEST(SceneYamlTest, JointValuesAtTheLimitsAreAccepted) {
  std::string text = Edit(kValid, "torso: 0.02", "torso: 0.33");
  text = Edit(text, kHeadLine,
              "  head: {pan: 3.007, tilt: -0.471238}\n"
              "  right_arm: [-2.2854, 1.3963, 0.8, 0, 0, -2.18, 0]\n"
              "  right_gripper: 0.09\n");
  const Scene s = ParseScene(text, kOrigin);
  EXPECT_EQ(s.robot.torso_m, 0.33);
  EXPECT_EQ(s.robot.right_gripper_m, 0.09);
}

// Scenes built in code go through the same rules.
TEST(SceneYamlTest, ValidateSceneRejectsBadScenesBuiltInCode) {
  {
    Scene s = FullScene();
    s.objects[0].shape = Cylinder(PoseOf(s.objects[0].shape), 0.0, 0.1);
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }),
                   {"code: objects[0].radius: expected a positive number, got 0"});
  }
  {
    Scene s = FullScene();
    s.objects[1].id = "can";
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }),
                   {"code: objects[1].id: expected a unique id"});
  }
  {
    Scene s = FullScene();
    s.table.X_world_table.linear() *= 2.0;
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }),
                   {"code: table.pose: expected a rigid pose"});
  }
  {
    Scene s = FullScene();
    s.robot.right_arm[1] = std::nan("");
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }),
                   {"code: robot.right_arm[1]: expected a finite angle"});
  }
  {
    Scene s = FullScene();
    s.cabinet->outer_size.y() = 0.04;  // narrower than its two walls
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }), {"code: cabinet"});
  }
  {
    Scene s = FullScene();
    s.regions[0].name = "";
    ExpectContains(ErrorOf([&] { ValidateScene(s, "code"); }),
                   {"code: regions[0].name: expected a non-empty name"});
  }
}

TEST(SceneYamlTest, MissingFileNamesThePath) {
  const std::string path = kDatasets + "/scenes/no_such_scene.yaml";
  ExpectContains(ErrorOf([&] { LoadScene(path); }), {path + ": no such scene file"});
  ExpectContains(ErrorOf([&] { LoadScene(kDatasets); }), {kDatasets + ": is a directory"});
}

TEST(SceneYamlTest, LoadSceneErrorsNameTheFile) {
  const std::string path = TempPath("bad");
  {
    std::ofstream out(path);
    out << Edit(kValid, "radius: 0.033", "radius: -1");
  }
  const std::string message = ErrorOf([&] { LoadScene(path); });
  fs::remove(path);
  ExpectContains(message, {path + ": objects[0].radius: expected a positive number, got -1"});
}

TEST(SceneYamlTest, SaveSceneToAMissingDirectoryFails) {
  const std::string path = "/nonexistent_pickplace_dir/scene.yaml";
  ExpectContains(ErrorOf([&] { SaveScene(FullScene(), path); }),
                 {path + ": cannot write the scene file"});
}

// The shipped malformed examples (also used by the command-line tests): each fails, naming the
// file and the field.
TEST(SceneYamlTest, ShippedBadScenesFailNamingTheField) {
  const std::map<std::string, std::vector<std::string>> expected = {
      {"arm_joint_out_of_limits.yaml", {"robot.right_arm[3]", "r_elbow_flex_joint"}},
      {"colour_out_of_range.yaml", {"objects[1].colour", "3 integers 0..255"}},
      {"duplicate_object_id.yaml", {"objects[1].id", "unique id"}},
      {"impossible_cabinet.yaml", {"cabinet.wall_thickness", "leave room inside"}},
      {"map_for_list.yaml", {"table.size", "expected 3 positive numbers"}},
      {"missing_table_size.yaml", {"table.size: missing", "expected 3 positive numbers"}},
      {"misspelt_key.yaml", {"table.colur: unknown key"}},
      {"nan_pose.yaml", {"objects[0].pose.xyz", "expected 3 finite numbers"}},
      {"negative_object_size.yaml",
       {"objects[1].size: expected 3 positive numbers, got [0.05, -0.07, 0.075]"}},
      {"object_sunk_into_table.yaml", {"objects[0].pose", "thing0", "table_top"}},
      {"overlapping_objects.yaml", {"objects[1].pose", "thing1", "thing0"}},
      {"syntax_error.yaml", {"YAML syntax error at line "}},
      {"unknown_shape.yaml", {"objects[0].shape", "box or cylinder", "got sphere"}},
      {"wrong_type_radius.yaml", {"objects[0].radius", "expected a positive number, got thick"}},
  };
  const fs::path dir = fs::path(kDatasets) / "scenes" / "bad";
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") found.push_back(entry.path().filename().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> listed;
  for (const auto& [name, parts] : expected) listed.push_back(name);
  EXPECT_EQ(found, listed) << "every file in " << dir << " needs an expectation here";
  for (const auto& [name, parts] : expected) {
    SCOPED_TRACE(name);
    const std::string path = (dir / name).string();
    const std::string message = ErrorOf([&] { LoadScene(path); });
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
    ExpectContains(message, parts);
  }
}

TEST(SceneYamlTest, SwapSceneLoadsAndRoundTrips) {
  const Scene s = LoadScene(kDatasets + "/scenes/swap.yaml");
  EXPECT_EQ(s.name, "swap");
  EXPECT_TRUE(s.cabinet.has_value());
  const SceneObject* can = s.FindObject("thing0");
  const SceneObject* box = s.FindObject("thing1");
  ASSERT_NE(can, nullptr);
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(ShapeKindName(can->shape), "cylinder");
  EXPECT_EQ(ShapeKindName(box->shape), "box");
  ExpectScenesEqual(s, ParseScene(SceneToYaml(s), "swap round trip"));
}

}  // namespace
}  // namespace pickplace::worldmodel
