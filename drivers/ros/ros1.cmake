# Finds ROS 1 (Noetic-era) as Debian packages it (ros-core, libroscpp-dev, librosbag-storage-dev,
# lib*-msgs-dev, libtf2-ros-dev) and defines the INTERFACE target pickplace_ros1_deps.
# Sets PICKPLACE_ROS1_FOUND (and PICKPLACE_ROS1_MISSING, what was not found).
#
# Why not find_package(roscpp ...): Debian ships catkin-generated configs, but
# rosbag_storageConfig.cmake pulls in ROS 2's pluginlib, whose config runs ament_cmake and needs
# the Python module ament_package of whichever python3 is first on PATH (it fails under pyenv),
# and the pkg-config files require modules Debian does not ship (pluginlib.pc, message_runtime.pc).
# Headers and libraries are all in the standard prefixes, so plain find_path/find_library is
# both simpler and more robust. bag.h includes <pluginlib/class_loader.hpp>, which Debian installs
# under /usr/include/pluginlib/ (ROS 2 layout), with class_loader, rcutils, rcpputils and
# ament_index_cpp under their own include/<name>/ folders: those go on the include path.
if(DEFINED PICKPLACE_ROS1_FOUND)
  return()
endif()

set(PICKPLACE_ROS1_MISSING "")
set(_ros1_include_dirs "")
foreach(_hdr ros/ros.h rosbag/bag.h tf2/buffer_core.h tf2_ros/buffer.h sensor_msgs/PointCloud2.h
        sensor_msgs/LaserScan.h sensor_msgs/JointState.h std_msgs/String.h std_srvs/Trigger.h
        visualization_msgs/MarkerArray.h trajectory_msgs/JointTrajectory.h tf2_msgs/TFMessage.h)
  string(MAKE_C_IDENTIFIER "${_hdr}" _var)
  find_path(PICKPLACE_ROS1_HDR_${_var} ${_hdr})
  if(PICKPLACE_ROS1_HDR_${_var})
    list(APPEND _ros1_include_dirs ${PICKPLACE_ROS1_HDR_${_var}})
  else()
    list(APPEND PICKPLACE_ROS1_MISSING ${_hdr})
  endif()
endforeach()
# Headers that live one folder down in Debian's layout.
foreach(_pair "xmlrpcpp;XmlRpc.h" "pluginlib;pluginlib/class_loader.hpp"
        "class_loader;class_loader/multi_library_class_loader.hpp"
        "rcutils;rcutils/logging_macros.h" "ament_index_cpp;ament_index_cpp/get_resource.hpp")
  list(GET _pair 0 _suffix)
  list(GET _pair 1 _hdr)
  find_path(PICKPLACE_ROS1_SUB_${_suffix} ${_hdr} PATH_SUFFIXES ${_suffix})
  if(PICKPLACE_ROS1_SUB_${_suffix})
    list(APPEND _ros1_include_dirs ${PICKPLACE_ROS1_SUB_${_suffix}})
  else()
    list(APPEND PICKPLACE_ROS1_MISSING ${_hdr})
  endif()
endforeach()
find_path(PICKPLACE_ROS1_SUB_rcpputils rcpputils/filesystem_helper.hpp PATH_SUFFIXES rcpputils)
if(PICKPLACE_ROS1_SUB_rcpputils)
  list(APPEND _ros1_include_dirs ${PICKPLACE_ROS1_SUB_rcpputils})
endif()

set(_ros1_libraries "")
foreach(_lib roscpp rosconsole roscpp_serialization rostime cpp_common xmlrpcpp rosbag_storage
        roslz4 tf2 tf2_ros console_bridge boost_system boost_thread boost_filesystem)
  find_library(PICKPLACE_ROS1_LIB_${_lib} ${_lib})
  if(PICKPLACE_ROS1_LIB_${_lib})
    list(APPEND _ros1_libraries ${PICKPLACE_ROS1_LIB_${_lib}})
  else()
    list(APPEND PICKPLACE_ROS1_MISSING lib${_lib})
  endif()
endforeach()
find_program(PICKPLACE_ROSCORE roscore)
find_program(PICKPLACE_ROSBAG rosbag)

if(PICKPLACE_ROS1_MISSING)
  set(PICKPLACE_ROS1_FOUND FALSE)
  message(STATUS "ROS 1 not found (missing: ${PICKPLACE_ROS1_MISSING}): drivers/ros is not built")
else()
  set(PICKPLACE_ROS1_FOUND TRUE)
  list(REMOVE_DUPLICATES _ros1_include_dirs)
  add_library(pickplace_ros1_deps INTERFACE)
  target_include_directories(pickplace_ros1_deps SYSTEM INTERFACE ${_ros1_include_dirs})
  target_link_libraries(pickplace_ros1_deps INTERFACE ${_ros1_libraries})
  message(STATUS "ROS 1 found (roscpp ${PICKPLACE_ROS1_LIB_roscpp}, roscore ${PICKPLACE_ROSCORE})")
endif()
