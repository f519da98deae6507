// Runs the pickplace executable as a user would and checks exit status, messages and outputs.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "drivers/pcd/pcd_io.h"
#include "drivers/pcd/recording.h"
#include "tests/support/datasets.h"
#include "tests/support/run_command.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::apps {
namespace {

namespace fs = std::filesystem;

using Result = testing::CommandResult;

Result RunPickplace(const std::string& args) {
  return testing::RunCommand(std::string(PICKPLACE_BIN) + " " + args);
}

std::size_t Lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::string Datasets() { return PICKPLACE_DATASETS_DIR; }

class PickplaceCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("pickplace_cmd_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PickplaceCommandTest, UsageAndHelp) {
  const Result none = RunPickplace("");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.out.find("usage: pickplace COMMAND"), std::string::npos);
  const Result help = RunPickplace("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("simulate"), std::string::npos);
  EXPECT_NE(help.out.find("check-scene"), std::string::npos);
  for (const char* cmd : {"simulate", "check-scene", "process", "segment"}) {
    const Result r = RunPickplace(std::string(cmd) + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.out.find(std::string("usage: pickplace ") + cmd), std::string::npos) << cmd;
  }
}

TEST_F(PickplaceCommandTest, BadArgumentsGiveOneLineAndStatusTwo) {
  for (const char* args : {"frobnicate", "simulate --bogus", "simulate --seed abc",
                           "simulate --out", "check-scene", "check-scene a.yaml b.yaml"}) {
    const Result r = RunPickplace(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1u) << args << ": " << r.out;
  }
  EXPECT_NE(RunPickplace("simulate --bogus").out.find("unknown option '--bogus'"),
            std::string::npos);
}

TEST_F(PickplaceCommandTest, BadInputFilesGiveOneLineAndStatusOne) {
  const Result missing = RunPickplace("simulate --quiet --scene " + (dir_ / "nope.yaml").string() +
                                      " --out " + dir_.string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(Lines(missing.out), 1u) << missing.out;
  EXPECT_NE(missing.out.find("nope.yaml"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "stereo.pcd"));
  for (const auto& entry : fs::directory_iterator(Datasets() + "/scenes/bad")) {
    const Result r = RunPickplace("check-scene " + entry.path().string());
    EXPECT_EQ(r.status, 1) << entry.path() << ": " << r.out;
    EXPECT_EQ(Lines(r.out), 1u) << r.out;
    EXPECT_NE(r.out.find(entry.path().filename().string()), std::string::npos) << r.out;
  }
}

TEST_F(PickplaceCommandTest, CheckSceneSummarisesTheSwapScene) {
  const Result r = RunPickplace("check-scene " + Datasets() + "/scenes/swap.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("scene 'swap' is valid"), std::string::npos);
  EXPECT_NE(r.out.find("thing0"), std::string::npos);
  EXPECT_NE(r.out.find("loc_back"), std::string::npos);
}

TEST_F(PickplaceCommandTest, SimulateWritesARecordingThatReadsBack) {
  const Result r = RunPickplace("simulate --seed 3 --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("thing0"), std::string::npos);
  EXPECT_NE(r.out.find("on the floor"), std::string::npos);
  for (const char* f : {"stereo.pcd", "laser.pcd", "scene.yaml", "manifest.yaml", "report.json"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
  const drivers::Recording rec = drivers::ReadRecording(dir_.string());
  ASSERT_EQ(rec.frames.size(), 1u);
  EXPECT_EQ(rec.manifest.seed, 3u);
  EXPECT_EQ(rec.frames[0].stereo.size(), 640u * 480u);
  ASSERT_TRUE(rec.frames[0].laser.has_value());
  EXPECT_GT(rec.frames[0].laser->size(), 10000u);
  const auto truth = worldmodel::LoadScene((dir_ / rec.manifest.scene_file).string());
  const auto original = worldmodel::LoadScene(Datasets() + "/scenes/swap.yaml");
  EXPECT_EQ(truth.objects.size(), original.objects.size());
  EXPECT_EQ(worldmodel::SceneToYaml(truth), worldmodel::SceneToYaml(original));
  std::ifstream report(dir_ / "report.json");
  std::stringstream json;
  json << report.rdbuf();
  EXPECT_NE(json.str().find("\"seed\": 3"), std::string::npos);
  EXPECT_NE(json.str().find("\"floor\": "), std::string::npos);
}

TEST_F(PickplaceCommandTest, SimulateIsDeterministicForASeed) {
  ASSERT_EQ(RunPickplace("simulate --quiet --seed 9 --out " + (dir_ / "a").string()).status, 0);
  ASSERT_EQ(RunPickplace("simulate --quiet --seed 9 --out " + (dir_ / "b").string()).status, 0);
  for (const char* f : {"stereo.pcd", "laser.pcd"}) {
    std::ifstream a(dir_ / "a" / f, std::ios::binary), b(dir_ / "b" / f, std::ios::binary);
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_GT(sa.str().size(), 1000u);
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
}

TEST_F(PickplaceCommandTest, ShippedRecordingIsCurrent) {
  // datasets/recordings/README.md: the shipped recording is `simulate --seed 1` of swap.yaml.
  ASSERT_EQ(RunPickplace("simulate --quiet --seed 1 --scene " + Datasets() +
                         "/scenes/swap.yaml --out " + dir_.string())
                .status,
            0);
  const auto fresh = drivers::ReadRecording(dir_.string());
  const auto shipped = drivers::ReadRecording(Datasets() + "/recordings/swap");
  ASSERT_EQ(shipped.frames.size(), 1u);
  EXPECT_EQ(shipped.manifest.seed, 1u);
  const auto same = [](const worldmodel::PointCloud& a, const worldmodel::PointCloud& b) {
    if (a.size() != b.size() || a.width != b.width) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a.points[i].allFinite() != b.points[i].allFinite()) return false;
      if (a.points[i].allFinite() && a.points[i] != b.points[i]) return false;
    }
    return a.X_base_sensor.isApprox(b.X_base_sensor, 1e-9);
  };
  EXPECT_TRUE(same(fresh.frames[0].stereo, shipped.frames[0].stereo))
      << "regenerate datasets/recordings/swap (see datasets/recordings/README.md)";
  EXPECT_TRUE(same(*fresh.frames[0].laser, *shipped.frames[0].laser))
      << "regenerate datasets/recordings/swap (see datasets/recordings/README.md)";
}

TEST_F(PickplaceCommandTest, ProcessWritesTheWorldModelAndTheCollisionMap) {
  const Result r =
      RunPickplace("process " + Datasets() + "/recordings/swap --out " + dir_.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("thing0   cylinder"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("against the ground truth"), std::string::npos);
  for (const char* f :
       {"world.json", "collision_map.pcd", "laser.bt", "collision_map.png", "known_objects.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
  const drivers::PcdContents dump = drivers::ReadPcd((dir_ / "collision_map.pcd").string());
  ASSERT_EQ(dump.labels.size(), dump.cloud.size());
  std::size_t per_layer[4] = {0, 0, 0, 0};
  for (auto l : dump.labels) {
    ASSERT_GE(l, 1u);
    ASSERT_LE(l, 3u);
    ++per_layer[l];
  }
  EXPECT_GT(per_layer[1], 1000u);
  EXPECT_GT(per_layer[2], 100u);
  EXPECT_GT(per_layer[3], 100u);
  std::ifstream in(dir_ / "world.json");
  std::stringstream json;
  json << in.rdbuf();
  for (const char* key : {"\"table\"", "\"front_edge\"", "\"cabinet_shelf0\"", "\"thing1\"",
                          "\"cylinder\"", "\"timings_ms\"", "\"horizontal_planes\""}) {
    EXPECT_NE(json.str().find(key), std::string::npos) << key;
  }
}

TEST_F(PickplaceCommandTest, ProcessTakesStereoAndLaserFiles) {
  const std::string rec = Datasets() + "/recordings/swap";
  const Result r = RunPickplace("process --quiet --stereo " + rec + "/stereo.pcd --laser " + rec +
                                "/laser.pcd --out " + dir_.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "world.json"));
}

TEST_F(PickplaceCommandTest, ProcessRejectsBadInputWithOneLine) {
  const Result missing =
      RunPickplace("process " + (dir_ / "nothing").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(Lines(missing.out), 1u) << missing.out;
  const Result both = RunPickplace("process " + Datasets() + "/recordings/swap --stereo x.pcd");
  EXPECT_EQ(both.status, 2);
  EXPECT_EQ(Lines(both.out), 1u) << both.out;
  const Result none = RunPickplace("process --out " + dir_.string());
  EXPECT_EQ(none.status, 2);
  fs::create_directories(dir_);
  std::ofstream(dir_ / "broken.pcd") << "VERSION 0.7\nFIELDS x y z\n";
  const Result broken = RunPickplace("process --quiet --stereo " + (dir_ / "broken.pcd").string() +
                                     " --out " + (dir_ / "o").string());
  EXPECT_EQ(broken.status, 1);
  EXPECT_EQ(Lines(broken.out), 1u) << broken.out;
  EXPECT_NE(broken.out.find("broken.pcd"), std::string::npos);
  // A camera-frame cloud (no base_link pose): no table, one line saying why.
  const Result camera = RunPickplace("process --quiet --stereo " +
                                     testing::ShippedCloud("table_scene_mug_stereo_textured.pcd") +
                                     " --out " + (dir_ / "o").string());
  EXPECT_EQ(camera.status, 1);
  EXPECT_EQ(Lines(camera.out), 1u) << camera.out;
  EXPECT_NE(camera.out.find("VIEWPOINT"), std::string::npos) << camera.out;
}

// Damaged recordings: a stereo PCD cut in half, a manifest naming a missing file, a manifest
// that is not YAML. Each ends with one line naming the file and status 1, and writes nothing.
TEST_F(PickplaceCommandTest, ProcessRejectsDamagedRecordings) {
  const auto copy = [&](const std::string& name) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    for (const auto& e : fs::directory_iterator(Datasets() + "/recordings/swap")) {
      fs::copy_file(e.path(), d / e.path().filename());
    }
    return d;
  };
  const fs::path cut = copy("cut");
  fs::resize_file(cut / "stereo.pcd", fs::file_size(cut / "stereo.pcd") / 2);
  const Result r1 =
      RunPickplace("process --quiet " + cut.string() + " --out " + (dir_ / "o1").string());
  EXPECT_EQ(r1.status, 1);
  EXPECT_EQ(Lines(r1.out), 1u) << r1.out;
  EXPECT_NE(r1.out.find("stereo.pcd"), std::string::npos) << r1.out;
  EXPECT_FALSE(fs::exists(dir_ / "o1" / "world.json"));

  const fs::path missing = copy("missing");
  fs::remove(missing / "laser.pcd");
  const Result r2 =
      RunPickplace("process --quiet " + missing.string() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(r2.status, 1);
  EXPECT_EQ(Lines(r2.out), 1u) << r2.out;
  EXPECT_NE(r2.out.find("laser.pcd"), std::string::npos) << r2.out;

  const fs::path garbage = copy("garbage");
  std::ofstream(garbage / "manifest.yaml") << "format: [unclosed\n  - : :\n";
  const Result r3 =
      RunPickplace("process --quiet " + garbage.string() + " --out " + (dir_ / "o3").string());
  EXPECT_EQ(r3.status, 1);
  EXPECT_EQ(Lines(r3.out), 1u) << r3.out;
  EXPECT_NE(r3.out.find("manifest.yaml"), std::string::npos) << r3.out;
}

TEST_F(PickplaceCommandTest, PlanMotionPicksTheBoxAndReportsTheCanBehindIt) {
  const Result box =
      RunPickplace("plan-motion --quiet --truth --pick thing1 --out " + (dir_ / "box").string());
  ASSERT_EQ(box.status, 0) << box.out;
  std::ifstream in(dir_ / "box" / "motion.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"status\": \"solved\""), std::string::npos) << json.substr(0, 400);
  EXPECT_NE(json.find("\"name\": \"approach\""), std::string::npos);
  EXPECT_NE(json.find("\"name\": \"lift\""), std::string::npos);
  EXPECT_TRUE(fs::file_size(dir_ / "box" / "motion.png") > 10000);
  // The can at the back: only by passing through the box, which the report names.
  const Result can =
      RunPickplace("plan-motion --truth --pick thing0 --out " + (dir_ / "can").string());
  ASSERT_EQ(can.status, 0) << can.out;
  EXPECT_NE(can.out.find("passes through thing1"), std::string::npos) << can.out;
  // A place as if held, perceived world model.
  const Result place = RunPickplace("plan-motion --quiet --place thing1 --region park_a --out " +
                                    (dir_ / "place").string());
  EXPECT_EQ(place.status, 0) << place.out;
  // Bad requests.
  EXPECT_EQ(
      RunPickplace("plan-motion --truth --pick nothing --out " + (dir_ / "x").string()).status, 1);
  EXPECT_EQ(RunPickplace("plan-motion --truth --place thing1").status, 2);
  EXPECT_EQ(RunPickplace("plan-motion --truth --pick thing1 --planner Magic").status, 2);
  EXPECT_EQ(RunPickplace("plan-motion --truth --place thing1 --region nowhere --out " +
                         (dir_ / "y").string())
                .status,
            1);
}

TEST_F(PickplaceCommandTest, SegmentLabelsTheMugSceneWithOneObject) {
  fs::create_directories(dir_);
  const std::string in = testing::ShippedCloud("table_scene_mug_stereo_textured.pcd");
  const std::string out = (dir_ / "labels.pcd").string();
  const Result r = RunPickplace("segment " + in + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("table and 1 object "), std::string::npos) << r.out;
  const auto original = drivers::ReadPcd(in);
  const auto labelled = drivers::ReadPcd(out);
  ASSERT_EQ(labelled.labels.size(), original.cloud.size());
  std::size_t counts[3] = {0, 0, 0};
  for (std::size_t i = 0; i < labelled.labels.size(); ++i) {
    ASSERT_LE(labelled.labels[i], 2u);
    ++counts[labelled.labels[i]];
    // Same points in the same order.
    if (original.cloud.points[i].allFinite()) {
      ASSERT_EQ(labelled.cloud.points[i], original.cloud.points[i]) << i;
    }
  }
  EXPECT_GT(counts[1], 100000u);  // the table
  EXPECT_GT(counts[2], 1000u);    // the mug
}

TEST_F(PickplaceCommandTest, SegmentWritesPartsWhenAsked) {
  fs::create_directories(dir_);
  const std::string cloud = testing::ShippedCloud("learn30.pcd");
  const Result r = RunPickplace("segment " + cloud + " --out " + (dir_ / "objects.pcd").string() +
                                " --parts " + (dir_ / "parts.pcd").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find(" parts ("), std::string::npos) << r.out;
  const auto objects = drivers::ReadPcd((dir_ / "objects.pcd").string());
  const auto parts = drivers::ReadPcd((dir_ / "parts.pcd").string());
  ASSERT_EQ(objects.labels.size(), parts.labels.size());
  std::set<std::uint32_t> object_ids(objects.labels.begin(), objects.labels.end());
  std::set<std::uint32_t> part_ids(parts.labels.begin(), parts.labels.end());
  EXPECT_GT(part_ids.size(), object_ids.size()) << "the occluded box is two parts of one object";
}

TEST_F(PickplaceCommandTest, SegmentRejectsBadInput) {
  EXPECT_EQ(RunPickplace("segment " + (dir_ / "none.pcd").string()).status, 1);
  const Result frame = RunPickplace("segment --frame sideways x.pcd");
  EXPECT_EQ(frame.status, 2);
  EXPECT_EQ(Lines(frame.out), 1u);
}

TEST_F(PickplaceCommandTest, TheParameterProfileIsPrintedCheckedAndRecorded) {
  fs::create_directories(dir_);
  const Result defaults = RunPickplace("params");
  EXPECT_EQ(defaults.status, 0) << defaults.out;
  EXPECT_NE(defaults.out.find("the compiled defaults"), std::string::npos);
  EXPECT_NE(defaults.out.find("laser_known_margin_m: 0.047"), std::string::npos);
  // What `params` prints is a profile every command reads back.
  {
    std::ofstream f(dir_ / "all.yaml");
    f << defaults.out;
  }
  EXPECT_EQ(RunPickplace("params --params " + (dir_ / "all.yaml").string()).status, 0);

  {
    std::ofstream f(dir_ / "mine.yaml");
    f << "perception:\n  collision_map:\n    laser_known_margin_m: 0.05\n";
  }
  const Result mine = RunPickplace("params --params " + (dir_ / "mine.yaml").string());
  EXPECT_EQ(mine.status, 0);
  EXPECT_NE(mine.out.find("laser_known_margin_m: 0.05\n"), std::string::npos);

  {
    std::ofstream f(dir_ / "bad.yaml");
    f << "perception:\n  colision_map:\n    laser_known_margin_m: 0.05\n";
  }
  const std::string out = " --out " + (dir_ / "out").string();
  for (const std::string cmd :
       {std::string("params"), "run" + out, "trials" + out,
        "process " + Datasets() + "/recordings/swap" + out, "plan-motion --pick thing1" + out}) {
    const Result bad = RunPickplace(cmd + " --params " + (dir_ / "bad.yaml").string());
    EXPECT_EQ(bad.status, 2) << cmd << ": " << bad.out;
    EXPECT_NE(bad.out.find("bad.yaml: perception.colision_map: unknown key"), std::string::npos)
        << cmd << ": " << bad.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "world.json"));

  // process records the profile it ran with.
  const Result process =
      RunPickplace("process " + Datasets() + "/recordings/swap --quiet --out " +
                   (dir_ / "p").string() + " --params " + (dir_ / "mine.yaml").string());
  ASSERT_EQ(process.status, 0) << process.out;
  std::ifstream world(dir_ / "p" / "world.json");
  const std::string json((std::istreambuf_iterator<char>(world)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"profile\""), std::string::npos);
  EXPECT_NE(json.find("mine.yaml"), std::string::npos);
  EXPECT_NE(json.find("\"laser_known_margin_m\": 0.05"), std::string::npos);
}

}  // namespace
}  // namespace pickplace::apps
