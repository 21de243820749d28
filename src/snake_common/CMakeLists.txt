cmake_minimum_required(VERSION 3.10)
project(snake_common)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS sensor_msgs)
find_package(yaml-cpp REQUIRED)
catkin_python_setup()  # python/snake_common: helpers of the rostests, benches and scripts

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_common snake_common_ros
  CATKIN_DEPENDS sensor_msgs
  DEPENDS YAML_CPP
  CFG_EXTRAS snake_common-extras.cmake
)
include(cmake/snake_common-extras.cmake)  # the same helpers for this package's own targets

# ROS-free core: options reader, Status/Fault, control loop, command-line flags.
add_library(snake_common src/options.cpp src/status.cpp src/control_loop.cpp src/command_line.cpp)
target_include_directories(snake_common PUBLIC include ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(snake_common PUBLIC ${YAML_CPP_LIBRARIES} pthread)

# JointState helpers: sensor_msgs' headers, no roscpp.
add_library(snake_common_ros src/joint_state.cpp)
target_include_directories(snake_common_ros PUBLIC include)
target_include_directories(snake_common_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
snake_common_warnings(snake_common snake_common_ros)

install(TARGETS snake_common snake_common_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_options test_control_loop test_status test_command_line)
    catkin_add_gtest(${t} test/${t}.cpp)
    target_link_libraries(${t} snake_common ${GTEST_MAIN_LIBRARIES})
  endforeach()
  catkin_add_gtest(test_joint_state test/test_joint_state.cpp)
  target_link_libraries(test_joint_state snake_common_ros ${GTEST_MAIN_LIBRARIES})
  snake_common_warnings(test_options test_control_loop test_status test_command_line test_joint_state)
endif()
