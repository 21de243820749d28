cmake_minimum_required(VERSION 3.10)
project(snake_arm_driver)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# One find_package(catkin): the tests' packages (rostest, snake_sim for the simulated motors) join it when testing;
# each target links what it uses (the core only the ROS-free libraries, the node no simulator).
set(ARM_DRIVER_COMPONENTS roscpp actionlib diagnostic_updater sensor_msgs std_srvs snake_msgs snake_can
  snake_kinematics snake_common)
if(CATKIN_ENABLE_TESTING)
  list(APPEND ARM_DRIVER_COMPONENTS rostest snake_sim)
endif()
find_package(catkin REQUIRED COMPONENTS ${ARM_DRIVER_COMPONENTS})
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_arm_driver_core
  CATKIN_DEPENDS snake_can snake_kinematics snake_common roscpp actionlib sensor_msgs std_srvs snake_msgs
  DEPENDS YAML_CPP
)

# REALPATH first: the package may be reached through a symlinked workspace.
get_filename_component(SNAKE_ARM_DRIVER_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${SNAKE_ARM_DRIVER_REAL_DIR}/../.." ABSOLUTE)

# ROS-free core: options, trajectories, transmission, the CAN cycle and state machine.
add_library(snake_arm_driver_core src/options.cpp src/trajectory.cpp src/transmission.cpp src/driver_core.cpp
  src/brake_sequencer.cpp src/bus_statistics.cpp src/encoder_tracker.cpp src/home_store.cpp src/motor_status.cpp
  src/trajectory_follower.cpp)
target_include_directories(snake_arm_driver_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
target_include_directories(snake_arm_driver_core SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_arm_driver_core PUBLIC ${YAML_CPP_LIBRARIES} pthread)
# Only the ROS-free libraries of the catkin dependencies: the core must not link roscpp.
foreach(lib ${catkin_LIBRARIES})
  if(lib MATCHES "snake_can|snake_kinematics|(^|/)(lib)?snake_common(\\.so)?$")
    target_link_libraries(snake_arm_driver_core PUBLIC ${lib})
  endif()
endforeach()

# The node: ROS adapter.
add_executable(snake_arm_driver_node nodes/arm_driver_node.cpp src/conversions.cpp)
set(DRIVER_ROS_LIBRARIES ${roscpp_LIBRARIES} ${actionlib_LIBRARIES} ${diagnostic_updater_LIBRARIES}
  ${snake_common_LIBRARIES} ${snake_can_LIBRARIES} ${snake_kinematics_LIBRARIES})
target_link_libraries(snake_arm_driver_node snake_arm_driver_core ${DRIVER_ROS_LIBRARIES})
add_dependencies(snake_arm_driver_node ${catkin_EXPORTED_TARGETS})
snake_common_warnings(snake_arm_driver_core snake_arm_driver_node)

install(TARGETS snake_arm_driver_core snake_arm_driver_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  set(DRIVER_TEST_DEFS SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml"
      SNAKE_DRIVER_YAML="${SNAKE_REPO_ROOT}/config/arm_driver.yaml"
      SNAKE_SIM_MOTORS_YAML="${SNAKE_REPO_ROOT}/config/sim_motors.yaml")
  foreach(t test_driver_options test_driver_trajectory test_driver_core test_driver_parts)
    catkin_add_gtest(${t} test/${t}.cpp TIMEOUT 300)
    target_link_libraries(${t} snake_arm_driver_core ${catkin_LIBRARIES})
    target_include_directories(${t} PRIVATE ${catkin_INCLUDE_DIRS})
    target_compile_definitions(${t} PRIVATE ${DRIVER_TEST_DEFS})
    snake_common_warnings(${t})
  endforeach()
  # rostest: the node against the simulated bus; the test process hosts the bus and the motor emulators so that
  # it injects faults and times the driver's reaction exactly.
  add_executable(test_driver_node EXCLUDE_FROM_ALL test/test_driver_node.cpp)
  target_link_libraries(test_driver_node snake_arm_driver_core ${DRIVER_ROS_LIBRARIES} ${catkin_LIBRARIES}
    ${GTEST_LIBRARIES})
  target_include_directories(test_driver_node PRIVATE ${GTEST_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_driver_node PRIVATE ${DRIVER_TEST_DEFS})
  snake_common_warnings(test_driver_node)
  add_dependencies(test_driver_node ${catkin_EXPORTED_TARGETS})
  add_dependencies(tests test_driver_node)
  add_rostest(test/driver.test DEPENDENCIES test_driver_node snake_arm_driver_node)
endif()
