# Tests of skygraph_import (issue 14). The bags are written by
# make_test_bags.py with Debian's python3-rosbag: an interpreter that imports
# rosbag, genpy and the sensor/nav/geometry message packages (the Debian
# /usr/bin/python3; a python3 of pyenv or a venv on PATH does not).
set(SKYGRAPH_ROS_PYTHON "")
find_program(SKYGRAPH_PATH_PYTHON3 python3)
foreach(candidate /usr/bin/python3 ${SKYGRAPH_PATH_PYTHON3})
  if(EXISTS "${candidate}")
    execute_process(COMMAND "${candidate}" -c "import rosbag, genpy.dynamic, sensor_msgs.msg, nav_msgs.msg, geometry_msgs.msg"
                    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(SKYGRAPH_ROS_PYTHON "${candidate}")
      break()
    endif()
  endif()
endforeach()
# make_test_ubx.py needs only the standard library.
set(SKYGRAPH_PLAIN_PYTHON "${SKYGRAPH_ROS_PYTHON}")
if(NOT SKYGRAPH_PLAIN_PYTHON AND SKYGRAPH_PATH_PYTHON3)
  set(SKYGRAPH_PLAIN_PYTHON "${SKYGRAPH_PATH_PYTHON3}")
endif()
if(NOT SKYGRAPH_ROS_PYTHON)
  message(STATUS "No python3 with rosbag (Debian python3-rosbag, python3-sensor-msgs, python3-nav-msgs): the bag tests will skip")
endif()

skygraph_add_test(ros_message_test SOURCES ros_message_test.cc LIBS skygraph_import)
skygraph_add_test(point_cloud2_test SOURCES point_cloud2_test.cc LIBS skygraph_import)
skygraph_add_test(import_test SOURCES import_test.cc LIBS skygraph_import skygraph_apps)
target_compile_definitions(import_test PRIVATE
  SKYGRAPH_ROS_PYTHON="${SKYGRAPH_ROS_PYTHON}"
  SKYGRAPH_IMPORT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/make_test_bags.py"
  SKYGRAPH_UBX_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/make_test_ubx.py"
  SKYGRAPH_PYTHON3="${SKYGRAPH_PLAIN_PYTHON}")
add_dependencies(import_test skygraph_import_bin skygraph_solve skygraph_detect)
