cmake_minimum_required(VERSION 3.10)
project(snake_base_driver)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS roscpp diagnostic_updater geometry_msgs nav_msgs sensor_msgs std_srvs tf2_ros
  tf2_eigen snake_can snake_common)
find_package(Eigen3 REQUIRED NO_MODULE)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_base_driver_core
  CATKIN_DEPENDS snake_can snake_common
)

# REALPATH first: the package may be reached through a symlinked workspace.
get_filename_component(BASE_DRIVER_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${BASE_DRIVER_REAL_DIR}/../.." ABSOLUTE)

# ROS-free core: options (YAML only through snake_common::OptionsReader), kinematics and odometry, the CAN cycle
# and state machine.
add_library(snake_base_driver_core src/options.cpp src/diff_drive.cpp src/driver_core.cpp)
target_include_directories(snake_base_driver_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_include_directories(snake_base_driver_core SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_base_driver_core PUBLIC pthread)
# Only the ROS-free libraries of the catkin dependencies (snake_can, snake_common but not snake_common_ros): the
# core must not link roscpp.
foreach(lib ${catkin_LIBRARIES})
  if(lib MATCHES "snake_can" OR lib MATCHES "(^|/)(lib)?snake_common(\\.so)?$")
    target_link_libraries(snake_base_driver_core PUBLIC ${lib})
  endif()
endforeach()

# The node: ROS adapter.
add_executable(base_driver nodes/base_driver.cpp src/conversions.cpp)
target_link_libraries(base_driver snake_base_driver_core ${catkin_LIBRARIES})
add_dependencies(base_driver ${catkin_EXPORTED_TARGETS})
snake_common_warnings(snake_base_driver_core base_driver)

install(TARGETS snake_base_driver_core base_driver
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

set(BASE_DRIVER_ROS_LIBRARIES ${catkin_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  find_package(catkin REQUIRED COMPONENTS rostest snake_sim)
  find_package(yaml-cpp REQUIRED)  # the options test writes edited copies of the shipped files
  set(BASE_DRIVER_TEST_DEFS SNAKE_BASE_YAML="${SNAKE_REPO_ROOT}/config/base.yaml"
      SNAKE_BASE_DRIVER_YAML="${SNAKE_REPO_ROOT}/config/base_driver.yaml"
      SNAKE_SIM_MOTORS_YAML="${SNAKE_REPO_ROOT}/config/sim_motors.yaml"
      SNAKE_SIM_BASE_PLANT_YAML="${SNAKE_REPO_ROOT}/config/sim_base_plant.yaml")
  foreach(t test_base_driver_options test_base_driver_kinematics test_base_driver_core)
    catkin_add_gtest(${t} test/${t}.cpp TIMEOUT 300)
    target_link_libraries(${t} snake_base_driver_core ${catkin_LIBRARIES})
    target_include_directories(${t} PRIVATE ${catkin_INCLUDE_DIRS})
    target_compile_definitions(${t} PRIVATE ${BASE_DRIVER_TEST_DEFS})
    snake_common_warnings(${t})
  endforeach()
  if(TARGET test_base_driver_options)
    target_link_libraries(test_base_driver_options ${YAML_CPP_LIBRARIES})
  endif()
  # rostests of the node, one per behaviour: against sim_base_plant (drive, timeout, nan) and against the wheel
  # drive emulators hosted by the test process, which injects the faults (fault); the node as a process of the test
  # with bad configurations (bad_config).
  add_executable(test_base_driver_node EXCLUDE_FROM_ALL test/test_base_driver_node.cpp)
  target_link_libraries(test_base_driver_node snake_base_driver_core ${BASE_DRIVER_ROS_LIBRARIES} ${catkin_LIBRARIES}
    ${GTEST_LIBRARIES} ${YAML_CPP_LIBRARIES})
  target_include_directories(test_base_driver_node PRIVATE ${GTEST_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_base_driver_node PRIVATE ${BASE_DRIVER_TEST_DEFS}
    BASE_DRIVER_EXE="$<TARGET_FILE:base_driver>")
  snake_common_warnings(test_base_driver_node)
  add_dependencies(test_base_driver_node ${catkin_EXPORTED_TARGETS})
  add_dependencies(tests test_base_driver_node)
  foreach(t base_driver_drive base_driver_timeout base_driver_nan base_driver_fault base_driver_bad_config)
    add_rostest(test/${t}.test DEPENDENCIES test_base_driver_node base_driver)
  endforeach()
endif()
