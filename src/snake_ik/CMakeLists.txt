cmake_minimum_required(VERSION 3.10)
project(snake_ik)

# ROS adapter of the IK solvers in snake_kinematics (roscpp is allowed here; the algorithms stay ROS-free) and the arm
# motion server (node arm_motion) over the ROS-free planning core snake_motion_planning.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(SNAKE_IK_CATKIN_DEPS roscpp pluginlib snake_common snake_kinematics snake_msgs geometry_msgs sensor_msgs)
set(SNAKE_ARM_MOTION_DEPS actionlib diagnostic_updater std_srvs tf2_ros trajectory_msgs visualization_msgs
  snake_motion_planning)
find_package(catkin REQUIRED COMPONENTS ${SNAKE_IK_CATKIN_DEPS} ${SNAKE_ARM_MOTION_DEPS} tf2_eigen)
find_package(Eigen3 REQUIRED NO_MODULE)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_ik_plugins snake_arm_motion
  CATKIN_DEPENDS ${SNAKE_IK_CATKIN_DEPS} ${SNAKE_ARM_MOTION_DEPS}
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# One library: the conversions and the three plugins (exported in ik_plugins.xml).
add_library(snake_ik_plugins src/conversions.cpp src/solver_plugins.cpp)
add_dependencies(snake_ik_plugins ${catkin_EXPORTED_TARGETS})
target_link_libraries(snake_ik_plugins ${catkin_LIBRARIES})
snake_common_warnings(snake_ik_plugins)

# The arm motion server (logic) and its thin node.
add_library(snake_arm_motion src/arm_motion_options.cpp src/motion_conversions.cpp src/arm_motion_server.cpp)
add_dependencies(snake_arm_motion ${catkin_EXPORTED_TARGETS})
target_link_libraries(snake_arm_motion snake_ik_plugins ${catkin_LIBRARIES})
snake_common_warnings(snake_arm_motion)
add_executable(arm_motion nodes/arm_motion.cpp)
target_link_libraries(arm_motion snake_arm_motion ${catkin_LIBRARIES})
snake_common_warnings(arm_motion)

install(TARGETS snake_ik_plugins snake_arm_motion
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS arm_motion RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES ik_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_ik_conversions test/test_conversions.cpp)
  if(TARGET test_ik_conversions)
    target_link_libraries(test_ik_conversions snake_ik_plugins ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
    target_compile_definitions(test_ik_conversions PRIVATE SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml")
    snake_common_warnings(test_ik_conversions)
  endif()
  # arm_motion's options file and conversions (no ROS master).
  catkin_add_gtest(test_arm_motion_parts test/test_arm_motion_parts.cpp)
  if(TARGET test_arm_motion_parts)
    target_link_libraries(test_arm_motion_parts snake_arm_motion ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
    target_compile_definitions(test_arm_motion_parts PRIVATE SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml"
      SNAKE_ARM_MOTION_YAML="${CMAKE_CURRENT_SOURCE_DIR}/config/arm_motion.yaml")
    snake_common_warnings(test_arm_motion_parts)
  endif()
  # One generic plugin test, run once per plugin by rostest (test/ik_plugin.test, parameter "plugin").
  add_executable(test_ik_plugin EXCLUDE_FROM_ALL test/test_ik_plugin.cpp)
  target_include_directories(test_ik_plugin PRIVATE ${GTEST_INCLUDE_DIRS})
  target_link_libraries(test_ik_plugin snake_ik_plugins ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  snake_common_warnings(test_ik_plugin)
  if(TARGET tests)
    add_dependencies(tests test_ik_plugin)
  endif()
  foreach(plugin pseudo_inverse ftl hybrid)
    add_rostest(test/ik_plugin.test ARGS plugin:=${plugin} DEPENDENCIES test_ik_plugin)
  endforeach()
  # arm_motion in sim.launch (Python rostests): refusals, preemption, driver fault, insertion through the hole.
  add_rostest(test/arm_motion_refusal_preempt.test DEPENDENCIES arm_motion)
  add_rostest(test/arm_motion_fault.test DEPENDENCIES arm_motion)
  add_rostest(test/arm_motion_insertion.test DEPENDENCIES arm_motion)
  add_rostest(test/arm_motion_tool_path.test DEPENDENCIES arm_motion)
endif()

# Tool-path figures in the model (make bench-motion): line and arc on pipe_girth_weld, deviation of the commanded path.
add_executable(snake_ik_bench_tool_path bench/bench_tool_path.cpp)
set_target_properties(snake_ik_bench_tool_path PROPERTIES OUTPUT_NAME bench_tool_path)
target_link_libraries(snake_ik_bench_tool_path snake_arm_motion ${catkin_LIBRARIES})
snake_common_warnings(snake_ik_bench_tool_path)
install(TARGETS snake_ik_bench_tool_path RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
