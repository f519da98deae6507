// The main of drivers_ros_live_test: roscore on a free loopback port and this process's ROS node,
// once for all tests (roscpp cannot be initialised twice in a process).
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include "tests/drivers/ros/ros_test_util.h"

namespace pickplace::drivers::ros1::testing {
namespace {

namespace fs = std::filesystem;

fs::path& RosTestDirRef() {
  static fs::path dir;
  return dir;
}

// Starts roscore and ros::init before the first test; stops them after the last.
class RosEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    RosTestDirRef() =
        fs::temp_directory_path() / ("pickplace_ros_live_test_" + std::to_string(getpid()));
    fs::remove_all(RosTestDirRef());
    fs::create_directories(RosTestDirRef() / "ros");
    const int port = FreeLoopbackPort();
    ASSERT_GT(port, 0);
    const std::string master = "http://127.0.0.1:" + std::to_string(port);
    setenv("ROS_MASTER_URI", master.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    setenv("ROS_HOSTNAME", "127.0.0.1", 1);
    setenv("ROS_HOME", (RosTestDirRef() / "ros").c_str(), 1);
    setenv("ROS_LOG_DIR", (RosTestDirRef() / "ros" / "log").c_str(), 1);
    core_ = Spawn({PICKPLACE_ROSCORE, "-p", std::to_string(port)}, RosTestDirRef() / "roscore.log");
    int argc = 1;
    char name[] = "pickplace_ros_live_test";
    char* argv[] = {name, nullptr};
    ros::init(argc, argv, "pickplace_ros_live_test", ros::init_options::NoSigintHandler);
    ASSERT_TRUE(WaitFor([] { return ros::master::check(); }, 30.0))
        << ReadFile(RosTestDirRef() / "roscore.log");
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
  }

  void TearDown() override {
    spinner_->stop();
    ros::shutdown();
    EXPECT_EQ(InterruptAndWait(core_, 20.0), 0) << ReadFile(RosTestDirRef() / "roscore.log");
    EXPECT_TRUE(WaitFor([&] { return GroupGone(core_); }, 10.0)) << "roscore left behind";
    if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(RosTestDirRef());
  }

 private:
  pid_t core_ = -1;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

}  // namespace

std::filesystem::path RosTestDir() { return RosTestDirRef(); }

}  // namespace pickplace::drivers::ros1::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new pickplace::drivers::ros1::testing::RosEnvironment);
  return RUN_ALL_TESTS();
}
