#include "drivers/ros/bag_recording.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "drivers/pcd/recording.h"
#include "drivers/sim/simulated_pr2.h"
#include "pipeline/perception.h"
#include "tests/support/run_command.h"
#include "worldmodel/scene_yaml.h"

namespace pickplace::drivers::ros1 {
namespace {

namespace fs = std::filesystem;

// One simulated capture of the swap scene, written as a PCD recording and as bags, once.
class BagRecordingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs each test as its own process, in parallel.
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("pickplace_bag_recording_test_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    const worldmodel::Scene scene =
        worldmodel::LoadScene(std::string(PICKPLACE_DATASETS_DIR) + "/scenes/swap.yaml");
    sim::SimulatedPr2 robot(scene, sim::SensorSimParams{}, 1);
    const double start = robot.now_s();
    const auto laser = robot.CaptureLaserSweep();
    const auto stereo = robot.CaptureStereo();
    pipeline::SensorFrame frame;
    frame.stereo = stereo.cloud;
    frame.laser = laser.cloud;
    frame.joints = robot.Joints();
    frame.stamp_s = robot.now_s();
    WriteRecording((*dir_ / "rec").string(), {frame}, "", 1);
    const SimulatedCapture capture{stereo.cloud, laser.cloud, start, robot.params().laser,
                                   robot.Joints()};
    scans_messages_ = WriteSimulatedBag((*dir_ / "scans.bag").string(), capture, BagLaser::kScans);
    WriteSimulatedBag((*dir_ / "cloud.bag").string(), capture, BagLaser::kCloud);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }

  static fs::path* dir_;
  static std::size_t scans_messages_;
};
fs::path* BagRecordingTest::dir_ = nullptr;
std::size_t BagRecordingTest::scans_messages_ = 0;

pipeline::PerceptionResult Perceive(const std::vector<pipeline::SensorFrame>& frames) {
  pipeline::Perception p;
  pipeline::PerceptionResult r;
  for (const auto& f : frames) r = p.Update(f);
  return r;
}

// The world model from the bag must be the one from the PCD recording, to about a millimetre.
void ExpectSameWorld(const worldmodel::WorldModel& a, const worldmodel::WorldModel& b) {
  constexpr double kTol = 1e-3;
  ASSERT_TRUE(a.table && b.table);
  EXPECT_NEAR(a.table->height_m, b.table->height_m, kTol);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((a.table->front_edge[i] - b.table->front_edge[i]).norm(), kTol);
  }
  ASSERT_TRUE(a.cabinet && b.cabinet);
  ASSERT_EQ(a.cabinet->parts.size(), b.cabinet->parts.size());
  for (std::size_t i = 0; i < a.cabinet->parts.size(); ++i) {
    const auto& pa = a.cabinet->parts[i];
    const auto& pb = b.cabinet->parts[i];
    EXPECT_EQ(pa.id, pb.id);
    EXPECT_LT((pa.box.center() - pb.box.center()).norm(), kTol) << pa.id;
    EXPECT_LT((pa.box.size() - pb.box.size()).norm(), kTol) << pa.id;
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  ASSERT_GE(a.objects.size(), 2u);
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_LT((a.objects[i].box.center() - b.objects[i].box.center()).norm(), kTol);
    EXPECT_LT((a.objects[i].box.size() - b.objects[i].box.size()).norm(), kTol);
    EXPECT_EQ(a.objects[i].cylinder.has_value(), b.objects[i].cylinder.has_value());
  }
  const double voxels_a = a.collision_map.stereo_voxel_count();
  EXPECT_NEAR(voxels_a, b.collision_map.stereo_voxel_count(), 0.002 * voxels_a);
  const double cells_a = a.collision_map.laser_cell_count();
  EXPECT_NEAR(cells_a, b.collision_map.laser_cell_count(), 0.002 * cells_a);
}

TEST_F(BagRecordingTest, ScanBagGivesThePcdWorldModel) {
  const auto pcd = ReadRecording(Path("rec"));
  const BagRecording bag = ReadBag(Path("scans.bag"));
  ASSERT_EQ(bag.frames.size(), 1u);
  EXPECT_EQ(bag.laser_source, "/tilt_scan");
  EXPECT_EQ(bag.sweeps, 1u);
  EXPECT_EQ(bag.topic_counts.at("/tilt_scan"), 100u);
  EXPECT_EQ(bag.topic_counts.at("/narrow_stereo_textured/points2"), 1u);
  ASSERT_TRUE(bag.frames[0].laser);
  // The same returns, assembled from the 100 scan lines with the bag's tf.
  EXPECT_EQ(bag.frames[0].laser->size(), pcd.frames[0].laser->size());
  EXPECT_TRUE(
      bag.frames[0].stereo.X_base_sensor.isApprox(pcd.frames[0].stereo.X_base_sensor, 1e-6));
  EXPECT_TRUE(bag.frames[0].stereo.organized());
  EXPECT_EQ(bag.frames[0].joints.Find("head_tilt_joint"),
            pcd.frames[0].joints.Find("head_tilt_joint"));
  ExpectSameWorld(Perceive(pcd.frames).world, Perceive(bag.frames).world);
}

TEST_F(BagRecordingTest, AssembledCloudBagGivesThePcdWorldModel) {
  const auto pcd = ReadRecording(Path("rec"));
  const BagRecording bag = ReadBag(Path("cloud.bag"));
  ASSERT_EQ(bag.frames.size(), 1u);
  EXPECT_EQ(bag.laser_source, "/tilt_scan_cloud");
  EXPECT_EQ(bag.topic_counts.count("/tilt_scan"), 0u);
  ExpectSameWorld(Perceive(pcd.frames).world, Perceive(bag.frames).world);
}

TEST_F(BagRecordingTest, CountsWhatItWrote) {
  rosbag::Bag bag(Path("scans.bag"), rosbag::bagmode::Read);
  rosbag::View view(bag);
  EXPECT_EQ(view.size(), scans_messages_);
  // 100 scans with their joint state and tf, the static tf and the stereo cloud; the cloud is
  // taken as the last scan line ends (t = 1 s), so that line's joint state and tf are its own.
  EXPECT_EQ(scans_messages_, 3u * 100u + 1u + 1u);
}

TEST_F(BagRecordingTest, RosbagInfoReadsIt) {
#ifdef PICKPLACE_ROSBAG
  const testing::CommandResult r =
      testing::RunCommand(std::string(PICKPLACE_ROSBAG) + " info " + Path("scans.bag"));
  const std::string& out = r.out;
  EXPECT_EQ(r.status, 0) << out;
  for (const char* topic :
       {"/narrow_stereo_textured/points2", "/tilt_scan", "/tf_static", "/tf ", "/joint_states"}) {
    EXPECT_NE(out.find(topic), std::string::npos) << topic << "\n" << out;
  }
  EXPECT_NE(out.find("sensor_msgs/LaserScan"), std::string::npos);
#else
  GTEST_SKIP() << "rosbag CLI not installed";
#endif
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadBag(path);
  } catch (const BagError& e) {
    return e.what();
  }
  return "";
}

TEST_F(BagRecordingTest, TruncatedBagNamesTheIndex) {
  const auto size = fs::file_size(Path("scans.bag"));
  fs::copy_file(Path("scans.bag"), Path("half.bag"), fs::copy_options::overwrite_existing);
  fs::resize_file(Path("half.bag"), size / 2);
  const std::string e = ErrorOf(Path("half.bag"));
  EXPECT_NE(e.find("half.bag"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("rosbag reindex"), std::string::npos) << e;
}

TEST_F(BagRecordingTest, BagWithoutStereoNamesTheTopic) {
  {
    rosbag::Bag in(Path("scans.bag"), rosbag::bagmode::Read);
    rosbag::Bag out(Path("nostereo.bag"), rosbag::bagmode::Write);
    for (const rosbag::MessageInstance& m : rosbag::View(in)) {
      if (m.getTopic() != "/narrow_stereo_textured/points2") {
        out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
    }
  }
  const std::string e = ErrorOf(Path("nostereo.bag"));
  EXPECT_NE(e.find("no stereo clouds on /narrow_stereo_textured/points2"), std::string::npos) << e;
  EXPECT_NE(e.find("/tilt_scan (sensor_msgs/LaserScan, 100)"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
}

TEST_F(BagRecordingTest, BagWithoutTfSaysSo) {
  {
    rosbag::Bag in(Path("scans.bag"), rosbag::bagmode::Read);
    rosbag::Bag out(Path("notf.bag"), rosbag::bagmode::Write);
    for (const rosbag::MessageInstance& m : rosbag::View(in)) {
      if (m.getTopic() != "/tf" && m.getTopic() != "/tf_static") {
        out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
    }
  }
  const std::string e = ErrorOf(Path("notf.bag"));
  EXPECT_NE(e.find("no /tf or /tf_static"), std::string::npos) << e;
}

TEST_F(BagRecordingTest, ForeignFilesAreNotBags) {
  std::ofstream(Path("text.bag")) << "this is a text file, renamed\n";
  EXPECT_NE(ErrorOf(Path("text.bag")).find("not a rosbag"), std::string::npos);
  EXPECT_NE(ErrorOf(Path("missing.bag")).find("no such file"), std::string::npos);
  std::ofstream(Path("empty.bag")).close();
  EXPECT_NE(ErrorOf(Path("empty.bag")).find("not a rosbag"), std::string::npos);
}

TEST(BagLaser, ParsesNames) {
  EXPECT_EQ(ParseBagLaser("scans"), BagLaser::kScans);
  EXPECT_EQ(ParseBagLaser("cloud"), BagLaser::kCloud);
  EXPECT_EQ(ParseBagLaser("both"), BagLaser::kBoth);
  EXPECT_THROW(ParseBagLaser("laser"), std::invalid_argument);
}

}  // namespace
}  // namespace pickplace::drivers::ros1
