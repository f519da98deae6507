#include "drivers/ros/ros_init.h"

#include <ros/ros.h>

namespace pickplace::drivers::ros1 {

std::vector<std::string> InitRos(const std::vector<std::string>& args,
                                 const std::string& default_name) {
  std::vector<std::string> storage;
  storage.reserve(args.size() + 1);
  storage.push_back("pickplace");
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  int argc = static_cast<int>(argv.size());
  ::ros::init(argc, argv.data(), default_name);
  // ros::init removed the ROS arguments from argv.
  return std::vector<std::string>(argv.begin() + 1, argv.begin() + argc);
}

bool WaitForMaster(double timeout_s) {
  ::ros::master::setRetryTimeout(::ros::WallDuration(std::max(0.1, timeout_s)));
  const auto deadline = ::ros::WallTime::now() + ::ros::WallDuration(timeout_s);
  while (::ros::WallTime::now() < deadline) {
    if (::ros::master::check()) return true;
    ::ros::WallDuration(0.1).sleep();
  }
  return ::ros::master::check();
}

std::string NodeName() { return ::ros::this_node::getName(); }

}  // namespace pickplace::drivers::ros1
