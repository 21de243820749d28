cmake_minimum_required(VERSION 3.10)
project(snake_world)
# Include paths are given per target: the core library gets snake_kinematics' only, the nodes catkin's (a superset).
#catkin_lint: ignore duplicate_include_path

# ROS-free core library (scene model, mesh import, ray-cast camera and 2-D lidar, collision) + thin ROS nodes.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# The strict options reader (core library only, no ROS) and snake_common_warnings().
find_package(snake_common REQUIRED)
find_package(embree 3 REQUIRED)
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)
find_package(Threads REQUIRED)

# The core links only snake_kinematics from the catkin world; the nodes get the ROS packages.
find_package(catkin REQUIRED COMPONENTS snake_kinematics roscpp sensor_msgs geometry_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater std_srvs tf2_ros tf2_eigen rostest)
set(SNAKE_WORLD_CORE_INCLUDE_DIRS ${snake_kinematics_INCLUDE_DIRS})
set(SNAKE_WORLD_CORE_LIBRARIES ${snake_kinematics_LIBRARIES})

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_world
  # The ROS packages the nodes run with (catkin_lint: what a package finds and runs with is declared here).
  CATKIN_DEPENDS snake_common snake_kinematics roscpp sensor_msgs geometry_msgs visualization_msgs diagnostic_msgs
    std_srvs
  DEPENDS EIGEN3 YAML_CPP
)

# The repository's config/ for the tests only; installed programs carry no source-tree path.
get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

file(GLOB SNAKE_WORLD_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(snake_world ${SNAKE_WORLD_SOURCES})
target_include_directories(snake_world PUBLIC include ${SNAKE_WORLD_CORE_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(snake_world
  PUBLIC snake_common ${SNAKE_WORLD_CORE_LIBRARIES} ${YAML_CPP_LIBRARIES} Eigen3::Eigen
  PRIVATE embree fcl ${ASSIMP_LIBRARIES} Threads::Threads)
snake_common_warnings(snake_world)

# Nodes: thin adapters, all ROS <-> core conversions in include/snake_world/conversions.h.
add_library(snake_world_conversions STATIC nodes/conversions.cpp)
target_include_directories(snake_world_conversions PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_world_conversions PUBLIC snake_world ${catkin_LIBRARIES})
set_target_properties(snake_world_conversions PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(snake_world_conversions ${catkin_EXPORTED_TARGETS})
snake_common_warnings(snake_world_conversions)
foreach(node sim_camera sim_lidar collision_monitor)
  add_executable(${node} nodes/${node}.cpp)
  target_link_libraries(${node} snake_world_conversions)
  snake_common_warnings(${node})
  add_dependencies(${node} ${catkin_EXPORTED_TARGETS})
endforeach()

# Camera benchmark: rays per second and frame rate at 1280 x 720.
# Target name unique in a catkin workspace; the program is devel/lib/snake_world/bench_camera.
add_executable(snake_world_bench_camera bench/bench_camera.cpp)
set_target_properties(snake_world_bench_camera PROPERTIES OUTPUT_NAME bench_camera)
target_link_libraries(snake_world_bench_camera snake_world)
snake_common_warnings(snake_world_bench_camera)

# Lidar benchmark: time per revolution and the measured range noise against the model, as JSON.
add_executable(snake_world_bench_lidar bench/bench_lidar.cpp)
set_target_properties(snake_world_bench_lidar PROPERTIES OUTPUT_NAME bench_lidar)
target_link_libraries(snake_world_bench_lidar snake_world)
snake_common_warnings(snake_world_bench_lidar)

install(TARGETS snake_world sim_camera sim_lidar collision_monitor snake_world_bench_camera snake_world_bench_lidar
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Every test/test_*.cpp is one gtest, target test_world_<name> (unique in a catkin workspace); the scene files and
  # arm.yaml come from the repository.
  file(GLOB SNAKE_WORLD_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cpp")
  foreach(test_source ${SNAKE_WORLD_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    if(test_name MATCHES "_ros$")
      continue()  # the rostests below
    endif()
    string(REGEX REPLACE "^test_" "test_world_" target ${test_name})
    set(test_libraries snake_world)
    if(test_name STREQUAL "test_conversions")
      set(test_libraries snake_world_conversions)
    endif()
    catkin_add_gtest(${target} ${test_source})
    if(TARGET ${target})
      target_link_libraries(${target} ${test_libraries} ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${target})
      target_compile_definitions(${target} PRIVATE
        SNAKE_SCENES_DIR="${SNAKE_REPO_ROOT}/config/scenes" SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml"
        SNAKE_WORLD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data" SNAKE_CONFIG_DIR="${SNAKE_REPO_ROOT}/config")
    endif()
  endforeach()

  # rostest: sim_camera publishes PointCloud2 + CameraInfo at full resolution (rate measured), and the collision
  # monitor reports the straight arm through the wall's hole as clear.
  add_rostest_gtest(test_world_sim_camera_ros test/sim_world.test test/test_sim_camera_ros.cpp)
  target_include_directories(test_world_sim_camera_ros PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_world_sim_camera_ros ${catkin_LIBRARIES})
  add_dependencies(test_world_sim_camera_ros sim_camera collision_monitor)
  snake_common_warnings(test_world_sim_camera_ros)

  # rostest: sim_lidar publishes LaserScan in frame laser with the configured beams, and ~fail stops it.
  add_rostest_gtest(test_world_sim_lidar_ros test/sim_lidar.test test/test_sim_lidar_ros.cpp)
  target_include_directories(test_world_sim_lidar_ros PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_world_sim_lidar_ros snake_world ${catkin_LIBRARIES})
  add_dependencies(test_world_sim_lidar_ros sim_lidar ${catkin_EXPORTED_TARGETS})
  snake_common_warnings(test_world_sim_lidar_ros)
endif()
