#include "drivers/pcd/recording.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "drivers/pcd/pcd_io.h"
#include "worldmodel/pose.h"

namespace pickplace::drivers {
namespace {

namespace fs = std::filesystem;

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           (std::string("recording_test_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

pipeline::SensorFrame Frame(double stamp, bool with_laser) {
  pipeline::SensorFrame f;
  f.stereo.width = 2;
  f.stereo.height = 1;
  f.stereo.points = {{0.1f, 0.2f, 1.0f}, {0.3f, -0.2f, 1.5f}};
  f.stereo.X_base_sensor = worldmodel::MakePose(0.1, 0.06, 1.2, -1.9, 0, -1.6);
  if (with_laser) {
    worldmodel::PointCloud l;
    l.width = 3;
    l.points = {{1, 0, 0}, {2, 0, -1}, {0.5f, 0.5f, -0.9f}};
    l.X_base_sensor = worldmodel::MakePose(0.05, 0, 0.99, 0, 0.35, 0);
    f.laser = l;
  }
  f.joints.names = {"torso_lift_joint", "head_tilt_joint"};
  f.joints.positions = {0.02, 0.6};
  f.stamp_s = stamp;
  return f;
}

TEST_F(RecordingTest, SingleFrameRoundTripsWithTheDocumentedFileNames) {
  const auto m = WriteRecording(dir_.string(), {Frame(1.5, true)}, "scene.yaml", 42);
  ASSERT_EQ(m.frames.size(), 1u);
  EXPECT_TRUE(fs::exists(dir_ / "stereo.pcd"));
  EXPECT_TRUE(fs::exists(dir_ / "laser.pcd"));
  EXPECT_TRUE(fs::exists(dir_ / "manifest.yaml"));
  const Recording r = ReadRecording(dir_.string());
  EXPECT_EQ(r.manifest.seed, 42u);
  EXPECT_EQ(r.manifest.scene_file, "scene.yaml");
  ASSERT_EQ(r.frames.size(), 1u);
  const auto& f = r.frames[0];
  EXPECT_DOUBLE_EQ(f.stamp_s, 1.5);
  ASSERT_EQ(f.stereo.size(), 2u);
  EXPECT_EQ(f.stereo.points[1], Eigen::Vector3f(0.3f, -0.2f, 1.5f));
  ASSERT_TRUE(f.laser.has_value());
  EXPECT_EQ(f.laser->size(), 3u);
  EXPECT_TRUE(f.laser->X_base_sensor.isApprox(Frame(0, true).laser->X_base_sensor, 1e-6));
  EXPECT_EQ(f.joints.names, Frame(0, true).joints.names);
  EXPECT_EQ(f.joints.Find("head_tilt_joint").value_or(-1), 0.6);
  EXPECT_FALSE(f.joints.Find("no_such_joint").has_value());
}

TEST_F(RecordingTest, SeveralFramesGetNumberedFilesAndLaserIsOptional) {
  WriteRecording(dir_.string(), {Frame(0, true), Frame(1, false)}, "", 0);
  EXPECT_TRUE(fs::exists(dir_ / "stereo_000.pcd"));
  EXPECT_TRUE(fs::exists(dir_ / "laser_000.pcd"));
  EXPECT_TRUE(fs::exists(dir_ / "stereo_001.pcd"));
  EXPECT_FALSE(fs::exists(dir_ / "laser_001.pcd"));
  const Recording r = ReadRecording(dir_.string());
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_TRUE(r.frames[0].laser.has_value());
  EXPECT_FALSE(r.frames[1].laser.has_value());
  EXPECT_TRUE(r.manifest.scene_file.empty());
}

TEST_F(RecordingTest, BrokenRecordingsSayWhatIsWrong) {
  EXPECT_THROW(ReadRecording((dir_ / "nothing").string()), RecordingError);
  fs::create_directories(dir_);
  try {
    ReadRecording(dir_.string());
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.yaml"), std::string::npos);
  }
  auto manifest = [&](const std::string& text) { std::ofstream(dir_ / "manifest.yaml") << text; };
  manifest("format: pickplace-recording\nversion: 7\nframes: [{stereo: s.pcd}]\n");
  EXPECT_THROW(ReadRecording(dir_.string()), RecordingError);
  manifest("format: pickplace-recording\nversion: 1\nframes: [{laser: l.pcd}]\n");
  try {
    ReadRecording(dir_.string());
    FAIL();
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("frames[0]"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("stereo"), std::string::npos);
  }
  manifest("format: pickplace-recording\nversion: 1\nframes: [{stereo: gone.pcd}]\n");
  try {
    ReadRecording(dir_.string());
    FAIL();
  } catch (const PcdError& e) {
    EXPECT_NE(std::string(e.what()).find("gone.pcd"), std::string::npos);
  }
  manifest("format: [unclosed\n");
  EXPECT_THROW(ReadRecording(dir_.string()), RecordingError);
  manifest("format: pickplace-recording\nversion: 1\nframes: [{stereo: s.pcd, stamp: soon}]\n");
  EXPECT_THROW(ReadRecording(dir_.string()), RecordingError);
}

// Inputs the manifest fuzzer (fuzz/manifest_fuzz.cc) found; each once escaped as another
// exception type.
TEST_F(RecordingTest, FuzzFindingsGiveRecordingErrors) {
  fs::create_directories(dir_);
  const std::string path = (dir_ / "manifest.yaml").string();
  // yaml-cpp threw YAML::BadSubscript: joints given as a scalar, not a map.
  std::ofstream(path) << "format: pickplace-recording\nversion: 1\n"
                         "frames:\n  - stereo: s.pcd\n    joints: 3\n";
  try {
    ReadManifest(path);
    FAIL() << "no error for joints that are not a map";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("frames[0].joints: expected a map"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pickplace::drivers
