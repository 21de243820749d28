cmake_minimum_required(VERSION 3.10)
project(snake_motion_planning)

# ROS-free core library: OctoMap world model, FCL collision checks, OMPL insertion planning, time parameterisation.
# The OctoMap / FCL / OMPL headers are included by src/*.cpp only (world_model, collision_checker,
# insertion_planner), never by the public headers.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# snake_world is for bench_insertion and the tests only (they sample the scene files into point clouds); the library
# does not link it.
find_package(catkin REQUIRED COMPONENTS snake_common snake_kinematics snake_world)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_motion_planning
  CATKIN_DEPENDS snake_common snake_kinematics
  DEPENDS EIGEN3 YAML_CPP OCTOMAP OMPL
)

get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

file(GLOB SNAKE_MOTION_PLANNING_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(snake_motion_planning ${SNAKE_MOTION_PLANNING_SOURCES})
target_include_directories(snake_motion_planning PUBLIC include)
# catkin's include paths (snake_common, snake_kinematics, snake_world and what they export: headers only, the library
# links neither snake_world nor ROS).
target_include_directories(snake_motion_planning SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS}
  ${YAML_CPP_INCLUDE_DIR})
target_include_directories(snake_motion_planning SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})
target_link_libraries(snake_motion_planning
  PUBLIC ${snake_kinematics_LIBRARIES} ${snake_common_LIBRARIES} ${YAML_CPP_LIBRARIES}
  PRIVATE fcl ${OCTOMAP_LIBRARIES} ${OMPL_LIBRARIES})
snake_common_warnings(snake_motion_planning)

# bench_insertion: planning time, success and clearance over 10 displaced start poses in plate_behind_wall (JSON).
add_executable(snake_motion_planning_bench_insertion bench/bench_insertion.cpp)
set_target_properties(snake_motion_planning_bench_insertion PROPERTIES OUTPUT_NAME bench_insertion)
target_include_directories(snake_motion_planning_bench_insertion PRIVATE test)
target_link_libraries(snake_motion_planning_bench_insertion snake_motion_planning ${snake_world_LIBRARIES})
snake_common_warnings(snake_motion_planning_bench_insertion)

install(TARGETS snake_motion_planning snake_motion_planning_bench_insertion
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Every test/test_*.cpp is one gtest, target test_motion_<name> (unique in a catkin workspace); test/*.h are
  # shared helpers (also used by the bench).
  file(GLOB SNAKE_MOTION_PLANNING_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cpp")
  foreach(test_source ${SNAKE_MOTION_PLANNING_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    string(REGEX REPLACE "^test_" "test_motion_" target ${test_name})
    catkin_add_gtest(${target} ${test_source})
    if(TARGET ${target})
      target_include_directories(${target} PRIVATE test)
      target_link_libraries(${target} snake_motion_planning ${snake_world_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${target})
      target_compile_definitions(${target} PRIVATE
        SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml"
        SNAKE_SCENES_DIR="${SNAKE_REPO_ROOT}/config/scenes"
        SNAKE_MOTION_PLANNING_YAML="${CMAKE_CURRENT_SOURCE_DIR}/config/motion_planning.yaml")
    endif()
  endforeach()
endif()
