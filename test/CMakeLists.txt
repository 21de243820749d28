cmake_minimum_required(VERSION 3.10)
project(snake_system_tests)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(CATKIN_ENABLE_TESTING)
  set(SYSTEM_TESTS_COMPONENTS roscpp rostest tf2_ros urdf snake_msgs sensor_msgs std_msgs std_srvs tf2_eigen
    snake_common snake_kinematics snake_world snake_ut snake_sim snake_nav)
endif()
find_package(catkin REQUIRED COMPONENTS ${SYSTEM_TESTS_COMPONENTS})
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(yaml-cpp REQUIRED)
  find_package(Eigen3 REQUIRED)
  # REALPATH first: the package may be reached through a symlinked workspace.
  get_filename_component(SYSTEM_TESTS_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
  get_filename_component(WORKSPACE_ROOT "${SYSTEM_TESTS_REAL_DIR}/.." ABSOLUTE)
  include_directories(${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})

  # Shipped configuration and the generated URDF agree (no ROS master needed).
  catkin_add_gtest(test_description src/test_description.cpp)
  target_compile_definitions(test_description PRIVATE WORKSPACE_ROOT="${WORKSPACE_ROOT}")
  target_link_libraries(test_description ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})

  # Every shipped YAML loads through its typed loader; a file no loader claims fails (no ROS master needed).
  # snake_sim_instrument is snake_sim's own (not exported) library: a target of this catkin_make workspace.
  catkin_add_gtest(test_config src/test_config.cpp)
  target_compile_definitions(test_config PRIVATE WORKSPACE_ROOT="${WORKSPACE_ROOT}")
  target_link_libraries(test_config snake_sim_instrument ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})

  # snake_msgs' trajectory action is wire-compatible with control_msgs'.
  catkin_add_gtest(test_msgs src/test_msgs.cpp)
  target_link_libraries(test_msgs ${catkin_LIBRARIES})
  add_dependencies(test_msgs ${catkin_EXPORTED_TARGETS})

  # description.launch brings up the tf tree with the expected straight-arm geometry.
  add_rostest_gtest(test_tf_tree description_tf.test src/test_tf_tree.cpp)
  target_link_libraries(test_tf_tree ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  add_rostest(description_tf_bent.test DEPENDENCIES test_tf_tree)
  add_rostest(sim_bringup.test DEPENDENCIES test_tf_tree)
  add_rostest(replay.test DEPENDENCIES test_tf_tree)

  # The ultrasonic chain end to end: snake_sim's sim_instrument and snake_ut's ut_imaging over TCP.
  add_rostest_gtest(test_ut_chain ut_chain.test src/test_ut_chain.cpp)
  target_link_libraries(test_ut_chain ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
  add_dependencies(test_ut_chain ${catkin_EXPORTED_TARGETS})

  # snake_nav's localisation in sim.launch scene:=plant_room against the true base pose (a Python rostest).
  add_rostest(localization_sim.test)

  snake_common_warnings(test_description test_config test_msgs test_tf_tree test_ut_chain)
endif()
