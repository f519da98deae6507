// Issue 7's extreme perception inputs through the pickplace command, as a user runs them: a
// 5-million-point cloud, a cloud far outside the workspace, and an empty cabinet.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "drivers/pcd/pcd_io.h"
#include "drivers/pcd/recording.h"
#include "pipeline/cloud_thinning.h"
#include "tests/support/run_command.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::pipeline {
namespace {

namespace fs = std::filesystem;

using Result = testing::CommandResult;

Result RunPickplace(const std::string& args) {
  return testing::RunCommand(std::string(PICKPLACE_BIN) + " " + args);
}

std::string Datasets() { return PICKPLACE_DATASETS_DIR; }

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The number of lines naming a perceived object ("  thing<N> ...").
int ObjectLines(const std::string& out) {
  int n = 0;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) n += line.rfind("  thing", 0) == 0;
  return n;
}

class ExtremeInputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("pickplace_extreme_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// 2592 x 1944 = 5,038,848 points: the swap frame as a 5-megapixel camera would see it. `process`
// thins it on input and finds the swap world; `segment` samples it more coarsely, labels every
// point and finds as many objects as in the original 640 x 480 frame.
TEST_F(ExtremeInputsTest, AFiveMillionPointCloudIsThinnedWithANote) {
  const drivers::Recording rec = drivers::ReadRecording(Datasets() + "/recordings/swap");
  const worldmodel::PointCloud big = ResampleOrganized(rec.frames.at(0).stereo, 2592, 1944);
  ASSERT_GE(big.size(), 5'000'000u);
  drivers::WritePcd(big, (dir_ / "big.pcd").string(), drivers::PcdEncoding::kBinary);
  drivers::WritePcd(*rec.frames.at(0).laser, (dir_ / "laser.pcd").string());

  const Result p =
      RunPickplace("process --stereo " + (dir_ / "big.pcd").string() + " --laser " +
                   (dir_ / "laser.pcd").string() + " --out " + (dir_ / "out").string());
  ASSERT_EQ(p.status, 0) << p.out;
  EXPECT_NE(p.out.find("note: the stereo cloud has 5038848 points, more than 1228800: thinned to "
                       "every 3rd row and column"),
            std::string::npos)
      << p.out;
  EXPECT_NE(p.out.find("cabinet: 4 parts"), std::string::npos) << p.out;
  EXPECT_EQ(ObjectLines(p.out), 2) << p.out;
  EXPECT_NE(ReadFile(dir_ / "out" / "world.json").find("thinned"), std::string::npos);

  // segment, in base_link like the pipeline, on the big cloud and on the original frame.
  drivers::WritePcd(rec.frames.at(0).stereo, (dir_ / "vga.pcd").string());
  const Result small = RunPickplace("segment " + (dir_ / "vga.pcd").string() +
                                    " --frame base --out " + (dir_ / "vga_labels.pcd").string());
  ASSERT_EQ(small.status, 0) << small.out;
  const Result s = RunPickplace("segment " + (dir_ / "big.pcd").string() + " --frame base --out " +
                                (dir_ / "labels.pcd").string());
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("note: the cloud has 5038848 points, more than 1228800: sampled every 6 x "
                       "6 pixels (3 times coarser)"),
            std::string::npos)
      << s.out;
  const auto objects = [](const std::string& out) {
    const std::size_t at = out.find("table and ");
    return at == std::string::npos ? -1 : std::stoi(out.substr(at + 10));
  };
  EXPECT_GT(objects(small.out), 0) << small.out;
  EXPECT_EQ(objects(s.out), objects(small.out)) << s.out << small.out;
  const drivers::PcdContents labels = drivers::ReadPcd((dir_ / "labels.pcd").string());
  EXPECT_EQ(labels.labels.size(), big.size());
}

// Every point 50 m in front of the robot: no table in view, said in one line, exit status 1, and
// world.json says what was not found and why.
TEST_F(ExtremeInputsTest, ACloudFarOutsideTheWorkspaceSaysNoTableInView) {
  const drivers::Recording rec = drivers::ReadRecording(Datasets() + "/recordings/swap");
  worldmodel::PointCloud far = rec.frames.at(0).stereo;
  far.X_base_sensor.pretranslate(Eigen::Vector3d(50.0, 0.0, 0.0));
  drivers::WritePcd(far, (dir_ / "far.pcd").string());
  const Result r = RunPickplace("process --stereo " + (dir_ / "far.pcd").string() + " --out " +
                                (dir_ / "out").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("pickplace process: no table found: no table in view: all "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("stereo points lie outside the workspace"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the nearest is 50."), std::string::npos) << r.out;
  const std::string world = ReadFile(dir_ / "out" / "world.json");
  EXPECT_NE(world.find("outside the workspace"), std::string::npos) << world;
  EXPECT_EQ(ObjectLines(r.out), 0);
}

// The swap scene with its two movable objects taken out (the books stay): table and cabinet are
// found, and the world model says there is nothing to move.
TEST_F(ExtremeInputsTest, AnEmptyCabinetGivesAWorldWithoutMovableObjects) {
  worldmodel::Scene scene = worldmodel::LoadScene(Datasets() + "/scenes/swap.yaml");
  std::vector<worldmodel::SceneObject> kept;
  for (const auto& o : scene.objects) {
    if (!o.movable) kept.push_back(o);
  }
  ASSERT_EQ(kept.size(), scene.objects.size() - 2);
  scene.objects = kept;
  scene.name = "empty_cabinet";
  worldmodel::SaveScene(scene, (dir_ / "empty.yaml").string());
  const Result sim = RunPickplace("simulate --scene " + (dir_ / "empty.yaml").string() + " --out " +
                                  (dir_ / "rec").string() + " --quiet");
  ASSERT_EQ(sim.status, 0) << sim.out;
  const Result r =
      RunPickplace("process " + (dir_ / "rec").string() + " --out " + (dir_ / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("cabinet: 4 parts"), std::string::npos) << r.out;
  EXPECT_EQ(ObjectLines(r.out), 0) << r.out;
  EXPECT_NE(r.out.find("note: no movable objects"), std::string::npos) << r.out;
  EXPECT_NE(ReadFile(dir_ / "out" / "world.json").find("no movable objects"), std::string::npos);
}

}  // namespace
}  // namespace pickplace::pipeline
