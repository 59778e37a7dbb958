# skygraph_import (issue 14): ROS 1 bags and u-blox UBX into the log layout.
# ROS appears only here: Debian's rosbag_storage and sensor_msgs, found as
# files and wrapped in imported targets (their catkin CMake configs pull in
# ament's Python machinery through pluginlib; their pkg-config files name a
# missing pluginlib.pc).
find_path(ROSBAG_STORAGE_INCLUDE_DIR rosbag/bag.h)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h)
find_path(ROS_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(ROS_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_path(ROS_RCUTILS_INCLUDE_DIR rcutils/logging_macros.h PATH_SUFFIXES rcutils)
find_path(ROS_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(ROS_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_resource.hpp PATH_SUFFIXES ament_index_cpp)
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_library(ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization)
find_library(ROSTIME_LIBRARY rostime)
find_library(ROS_CPP_COMMON_LIBRARY cpp_common)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge)
foreach(v ROSBAG_STORAGE_INCLUDE_DIR SENSOR_MSGS_INCLUDE_DIR ROS_PLUGINLIB_INCLUDE_DIR ROS_CLASS_LOADER_INCLUDE_DIR
          ROS_RCUTILS_INCLUDE_DIR ROS_RCPPUTILS_INCLUDE_DIR ROS_AMENT_INDEX_INCLUDE_DIR ROSBAG_STORAGE_LIBRARY
          ROSCPP_SERIALIZATION_LIBRARY ROSTIME_LIBRARY ROS_CPP_COMMON_LIBRARY CONSOLE_BRIDGE_LIBRARY)
  if(NOT ${v})
    message(FATAL_ERROR "${v} not found: skygraph_import needs Debian's librosbag-storage-dev and libsensor-msgs-dev "
                        "(bash scripts/install_deps.sh)")
  endif()
endforeach()
add_library(ROS1::rosbag_storage INTERFACE IMPORTED)
set_target_properties(ROS1::rosbag_storage PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${ROSBAG_STORAGE_INCLUDE_DIR};${SENSOR_MSGS_INCLUDE_DIR};${ROS_PLUGINLIB_INCLUDE_DIR};${ROS_CLASS_LOADER_INCLUDE_DIR};${ROS_RCUTILS_INCLUDE_DIR};${ROS_RCPPUTILS_INCLUDE_DIR};${ROS_AMENT_INDEX_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES "${ROSBAG_STORAGE_LIBRARY};${ROSCPP_SERIALIZATION_LIBRARY};${ROSTIME_LIBRARY};${ROS_CPP_COMMON_LIBRARY};${CONSOLE_BRIDGE_LIBRARY}")

add_library(skygraph_import
  bag_reader.cc
  importer.cc
  point_cloud2.cc
  ros_message.cc
)
target_include_directories(skygraph_import PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(skygraph_import PUBLIC skygraph_core skygraph_perception PRIVATE ROS1::rosbag_storage)
skygraph_target_options(skygraph_import)
skygraph_precompile(skygraph_import)

add_executable(skygraph_import_bin skygraph_import.cc ${PROJECT_SOURCE_DIR}/apps/flags/import_flags.cc)
set_target_properties(skygraph_import_bin PROPERTIES OUTPUT_NAME skygraph_import RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/apps)
target_link_libraries(skygraph_import_bin PRIVATE skygraph_import skygraph_flags)
skygraph_target_options(skygraph_import_bin)
