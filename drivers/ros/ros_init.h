#pragma once

// roscpp start-up for the pickplace commands that are ROS nodes. No ROS types in this header.

#include <string>
#include <vector>

namespace pickplace::drivers::ros1 {

/// Starts roscpp as a node named `default_name` (ros::init with the command line, so `__name:=`,
/// `__ns:=`, `__master:=`, `_param:=value` and topic remappings `from:=to` work as ROS users
/// expect; SIGINT shuts the node down) and returns the arguments that are not ROS's, for the
/// command's own parser. Does not contact the master.
std::vector<std::string> InitRos(const std::vector<std::string>& args,
                                 const std::string& default_name);

/// True when the ROS master (ROS_MASTER_URI) answers within `timeout_s`.
bool WaitForMaster(double timeout_s);

/// The node's resolved name (after __name:= and __ns:=), e.g. "/pickplace_live".
std::string NodeName();

}  // namespace pickplace::drivers::ros1
