cmake_minimum_required(VERSION 3.10)
project(snake_nav)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ROS-free core (map files, ICP-SLAM mapper and Monte-Carlo localisation on MRPT) + thin nodes.
find_package(catkin REQUIRED COMPONENTS roscpp actionlib diagnostic_updater geometry_msgs move_base_msgs nav_msgs
  sensor_msgs std_srvs tf2 tf2_ros tf2_geometry_msgs snake_common)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Boost REQUIRED)
# MRPT 2.5 from Debian (BSD-3): the slam module brings maps, obs, poses, bayes.
find_package(mrpt-slam REQUIRED)
find_package(mrpt-maps REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_nav
  CATKIN_DEPENDS snake_common roscpp actionlib geometry_msgs move_base_msgs nav_msgs sensor_msgs std_srvs
)

get_filename_component(SNAKE_NAV_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${SNAKE_NAV_REAL_DIR}/../.." ABSOLUTE)

# The core links snake_common's ROS-free library and MRPT (PRIVATE: the headers name no MRPT type).
add_library(snake_nav src/grid_map.cpp src/options.cpp src/slam.cpp src/planner.cpp src/controller.cpp src/docking.cpp
  src/navigator_options.cpp)
target_include_directories(snake_nav PUBLIC include)
target_include_directories(snake_nav SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_nav PRIVATE mrpt::slam mrpt::maps Eigen3::Eigen)
foreach(lib ${catkin_LIBRARIES})
  if(lib MATCHES "(^|/)(lib)?snake_common(\\.so)?$")
    target_link_libraries(snake_nav PUBLIC ${lib})
  endif()
endforeach()
snake_common_warnings(snake_nav)

# Nodes: ROS adapters.
foreach(node slam_mapper localization navigator)
  add_executable(${node} nodes/${node}.cpp)
  target_link_libraries(${node} snake_nav ${catkin_LIBRARIES})
  add_dependencies(${node} ${catkin_EXPORTED_TARGETS})
  snake_common_warnings(${node})
endforeach()

# The planner choice measured (bench/bench_planner.cpp): MRPT's PlannerSimple2D beside planPath (libmrpt-nav-dev).
find_package(mrpt-nav QUIET)
if(mrpt-nav_FOUND)
  add_executable(bench_planner bench/bench_planner.cpp)
  target_link_libraries(bench_planner snake_nav mrpt::nav mrpt::maps)
  snake_common_warnings(bench_planner)
  install(TARGETS bench_planner RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(TARGETS snake_nav slam_mapper localization navigator
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
catkin_install_python(PROGRAMS scripts/drive_route.py scripts/bench_nav.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_grid_map test_localizer test_navigation)
    catkin_add_gtest(${t} test/${t}.cpp TIMEOUT 300)
    target_link_libraries(${t} snake_nav ${GTEST_MAIN_LIBRARIES})
    target_compile_definitions(${t} PRIVATE SNAKE_REPO_ROOT="${SNAKE_REPO_ROOT}")
    snake_common_warnings(${t})
  endforeach()
  # Offline replay of a recorded docking run (rosbag_storage reads the bag; no ROS master).
  find_package(rosbag_storage REQUIRED)
  find_package(tf2_msgs REQUIRED)
  find_package(actionlib_msgs REQUIRED)
  catkin_add_gtest(test_dock_replay test/test_dock_replay.cpp TIMEOUT 120)
  target_include_directories(test_dock_replay SYSTEM PRIVATE ${rosbag_storage_INCLUDE_DIRS})
  target_link_libraries(test_dock_replay snake_nav ${rosbag_storage_LIBRARIES} ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
  target_compile_definitions(test_dock_replay PRIVATE SNAKE_REPO_ROOT="${SNAKE_REPO_ROOT}")
  snake_common_warnings(test_dock_replay)
  # The navigator in the simulation (sim.launch scene:=plant_room navigation:=true).
  find_package(rostest REQUIRED)
  foreach(t navigation_goal navigation_lidar_loss navigation_blocked)
    add_rostest(test/${t}.test)
  endforeach()
endif()
