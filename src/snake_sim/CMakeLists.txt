cmake_minimum_required(VERSION 3.10)
project(snake_sim)

# The simulator package. Its CAN part (include/snake_sim/can, src/can, test/can) is ROS-free; the world
# simulation adds its own directories beside it.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# snake_common: the strict options reader (core library, no ROS), JointState by name (snake_common_ros, for the
# nodes) and snake_common_warnings().
find_package(catkin REQUIRED COMPONENTS snake_can snake_common snake_kinematics)
find_package(yaml-cpp REQUIRED)
# The ROS nodes' dependencies are found one by one so that the ROS-free libraries never link roscpp.
find_package(roscpp REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(tf2_eigen REQUIRED)
find_package(std_srvs REQUIRED)
find_package(diagnostic_updater REQUIRED)
# The instrument emulator's ROS-free core needs snake_ut (protocol, forward model) and snake_world (scene loader)
# from the workspace; a workspace without them still builds the rest of the simulator, and says so.
find_package(snake_ut QUIET)
find_package(snake_world QUIET)
if(snake_ut_FOUND AND snake_world_FOUND)
  set(SNAKE_SIM_INSTRUMENT ON)
else()
  set(SNAKE_SIM_INSTRUMENT OFF)
  message(WARNING "snake_sim: snake_ut or snake_world not in this workspace: the instrument emulator (sim_instrument) "
                  "and its tests are not built")
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_sim_can snake_sim_plant
  CATKIN_DEPENDS snake_can snake_common snake_kinematics
  DEPENDS YAML_CPP
)

# The shipped YAML files at the repository root, for the tests only: the installed programs and nodes take every
# data file from a parameter or an option (the launch files give share/snake_bringup/config/...), never a built-in
# source-tree path. REALPATH first: the package may be reached through a symlinked workspace.
get_filename_component(SNAKE_SIM_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${SNAKE_SIM_REAL_DIR}/../.." ABSOLUTE)

# ---- CAN simulation: the library (everything in src/can except the *_main.cpp programs) ----
file(GLOB SNAKE_SIM_CAN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/can/*.cpp")
list(FILTER SNAKE_SIM_CAN_SOURCES EXCLUDE REGEX "_main\\.cpp$")
add_library(snake_sim_can ${SNAKE_SIM_CAN_SOURCES})
target_include_directories(snake_sim_can PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_sim_can PUBLIC snake_common ${catkin_LIBRARIES})
snake_common_warnings(snake_sim_can)

foreach(program sim_can_bus sim_motors bench_can)
  add_executable(${program} src/can/${program}_main.cpp)
  set_target_properties(${program} PROPERTIES OUTPUT_NAME ${program})
  target_link_libraries(${program} snake_sim_can)
  snake_common_warnings(${program})
  install(TARGETS ${program} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()
# Started by roslaunch, sim_can_bus is also a ROS node: its real-time figures on /diagnostics.
target_include_directories(sim_can_bus PRIVATE nodes ${roscpp_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS})
target_link_libraries(sim_can_bus ${roscpp_LIBRARIES} ${diagnostic_updater_LIBRARIES})

# ---- Arm plant: the ROS-free library (true arm from the true motor angles) and the node hosting it ----
file(GLOB SNAKE_SIM_PLANT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/plant/*.cpp")
add_library(snake_sim_plant ${SNAKE_SIM_PLANT_SOURCES})
target_include_directories(snake_sim_plant PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(snake_sim_plant PUBLIC snake_sim_can snake_common ${catkin_LIBRARIES})
snake_common_warnings(snake_sim_plant)

add_executable(sim_arm_plant nodes/sim_arm_plant.cpp)
target_include_directories(sim_arm_plant PRIVATE ${roscpp_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
  ${std_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS} ${tf2_eigen_INCLUDE_DIRS}
  ${diagnostic_updater_INCLUDE_DIRS})
target_link_libraries(sim_arm_plant snake_sim_plant snake_sim_can snake_common_ros ${roscpp_LIBRARIES}
  ${tf2_ros_LIBRARIES} ${diagnostic_updater_LIBRARIES})
snake_common_warnings(sim_arm_plant)
install(TARGETS sim_arm_plant RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- Base plant: the ROS-free differential drive (in snake_sim_plant) and the node hosting the wheel drives ----
add_executable(sim_base_plant nodes/sim_base_plant.cpp)
target_include_directories(sim_base_plant PRIVATE ${roscpp_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS}
  ${tf2_ros_INCLUDE_DIRS} ${tf2_eigen_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS})
target_link_libraries(sim_base_plant snake_sim_plant snake_sim_can ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES}
  ${diagnostic_updater_LIBRARIES})
snake_common_warnings(sim_base_plant)
install(TARGETS sim_base_plant RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- Phased-array instrument emulator: the ROS-free TCP server + frame synthesis, and the node hosting it ----
# (library snake_sim_instrument is for this package's node and tests; it is not exported)
if(SNAKE_SIM_INSTRUMENT)
  file(GLOB SNAKE_SIM_INSTRUMENT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/instrument/*.cpp")
  add_library(snake_sim_instrument ${SNAKE_SIM_INSTRUMENT_SOURCES})
  target_include_directories(snake_sim_instrument PUBLIC include ${snake_ut_INCLUDE_DIRS} ${snake_world_INCLUDE_DIRS})
  target_link_libraries(snake_sim_instrument PUBLIC snake_common ${snake_ut_LIBRARIES} ${snake_world_LIBRARIES})
  snake_common_warnings(snake_sim_instrument)

  add_executable(sim_instrument nodes/sim_instrument.cpp)
  target_include_directories(sim_instrument PRIVATE ${roscpp_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS}
    ${tf2_ros_INCLUDE_DIRS} ${tf2_eigen_INCLUDE_DIRS} ${std_srvs_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS})
  target_link_libraries(sim_instrument snake_sim_instrument ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES}
    ${diagnostic_updater_LIBRARIES})
  snake_common_warnings(sim_instrument)
  install(TARGETS sim_instrument snake_sim_instrument
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(TARGETS snake_sim_can snake_sim_plant
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Every test/can/test_*.cpp is one gtest target of the same name.
  file(GLOB SNAKE_SIM_CAN_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/can/test_*.cpp")
  foreach(test_source ${SNAKE_SIM_CAN_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    catkin_add_gtest(${test_name} ${test_source} TIMEOUT 120)
    if(TARGET ${test_name})
      target_link_libraries(${test_name} snake_sim_can ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${test_name})
      target_compile_definitions(${test_name} PRIVATE
        SNAKE_SIM_MOTORS_YAML="${SNAKE_REPO_ROOT}/config/sim_motors.yaml"
        SNAKE_SIM_BIN_DIR="${CATKIN_DEVEL_PREFIX}/lib/snake_sim")
      add_dependencies(${test_name} sim_can_bus sim_motors bench_can)  # test_sim_programs runs them
    endif()
  endforeach()
  # Every test/plant/test_plant_*.cpp is one gtest target of the same name.
  file(GLOB SNAKE_SIM_PLANT_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/plant/test_plant_*.cpp")
  list(FILTER SNAKE_SIM_PLANT_TESTS EXCLUDE REGEX "test_plant_node\\.cpp$")  # the rostest below
  foreach(test_source ${SNAKE_SIM_PLANT_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    catkin_add_gtest(${test_name} ${test_source} TIMEOUT 120)
    if(TARGET ${test_name})
      target_link_libraries(${test_name} snake_sim_plant ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${test_name})
      target_compile_definitions(${test_name} PRIVATE
        SNAKE_SIM_ARM_PLANT_YAML="${SNAKE_REPO_ROOT}/config/sim_arm_plant.yaml"
        SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml")
    endif()
  endforeach()
  # The base plant's gtest (test/plant/test_base_plant.cpp; test_base_plant_node.cpp is its rostest below).
  catkin_add_gtest(test_base_plant test/plant/test_base_plant.cpp TIMEOUT 120)
  if(TARGET test_base_plant)
    target_link_libraries(test_base_plant snake_sim_plant ${GTEST_MAIN_LIBRARIES})
    snake_common_warnings(test_base_plant)
    target_compile_definitions(test_base_plant PRIVATE
      SNAKE_SIM_BASE_PLANT_YAML="${SNAKE_REPO_ROOT}/config/sim_base_plant.yaml"
      SNAKE_SIM_MOTORS_YAML="${SNAKE_REPO_ROOT}/config/sim_motors.yaml"
      SNAKE_BASE_YAML="${SNAKE_REPO_ROOT}/config/base.yaml")
  endif()
  # rostest: sim_arm_plant publishes the true arm under sim/ and follows the in-process motors on the bus.
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_plant_node test/plant/sim_arm_plant.test test/plant/test_plant_node.cpp)
  if(TARGET test_plant_node)
    target_include_directories(test_plant_node PRIVATE ${roscpp_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS}
      ${geometry_msgs_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS})
    target_link_libraries(test_plant_node snake_sim_can ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES} ${GTEST_LIBRARIES})
    add_dependencies(test_plant_node sim_arm_plant sim_can_bus)
    snake_common_warnings(test_plant_node)
  endif()
  # rostest: sim_base_plant drives the true base from 0xA2 speed commands on its own bus (server in the test).
  add_rostest_gtest(test_base_plant_node test/plant/sim_base_plant.test test/plant/test_base_plant_node.cpp)
  if(TARGET test_base_plant_node)
    target_include_directories(test_base_plant_node PRIVATE ${roscpp_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS}
      ${tf2_ros_INCLUDE_DIRS})
    target_link_libraries(test_base_plant_node snake_sim_can ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES}
      ${GTEST_LIBRARIES})
    add_dependencies(test_base_plant_node sim_base_plant)
    snake_common_warnings(test_base_plant_node)
  endif()
  # Every test/instrument/test_sim_instrument_*.cpp but the node test is one gtest target of the same name.
  if(SNAKE_SIM_INSTRUMENT)
    file(GLOB SNAKE_SIM_INSTRUMENT_TESTS CONFIGURE_DEPENDS
      "${CMAKE_CURRENT_SOURCE_DIR}/test/instrument/test_sim_instrument_*.cpp")
    list(FILTER SNAKE_SIM_INSTRUMENT_TESTS EXCLUDE REGEX "test_sim_instrument_node\\.cpp$")  # the rostest below
    foreach(test_source ${SNAKE_SIM_INSTRUMENT_TESTS})
      get_filename_component(test_name ${test_source} NAME_WE)
      catkin_add_gtest(${test_name} ${test_source})
      if(TARGET ${test_name})
        target_link_libraries(${test_name} snake_sim_instrument ${GTEST_MAIN_LIBRARIES})
        snake_common_warnings(${test_name})
        target_compile_definitions(${test_name} PRIVATE
          SNAKE_SIM_INSTRUMENT_YAML="${SNAKE_REPO_ROOT}/config/sim_instrument.yaml"
          SNAKE_PROBE_YAML="${SNAKE_REPO_ROOT}/config/probe_5l64.yaml"
          SNAKE_TFM_YAML="${SNAKE_REPO_ROOT}/config/tfm.yaml"
          SNAKE_SCENES_DIR="${SNAKE_REPO_ROOT}/config/scenes")
      endif()
    endforeach()
    # rostest: sim_instrument serves a client (configure, trigger, busy, garbage) with the probe pose from tf.
    add_rostest_gtest(test_sim_instrument_node test/instrument/sim_instrument.test
      test/instrument/test_sim_instrument_node.cpp)
    if(TARGET test_sim_instrument_node)
      target_include_directories(test_sim_instrument_node PRIVATE ${roscpp_INCLUDE_DIRS} ${std_srvs_INCLUDE_DIRS})
      target_link_libraries(test_sim_instrument_node ${snake_ut_LIBRARIES} ${roscpp_LIBRARIES} ${GTEST_LIBRARIES})
      target_include_directories(test_sim_instrument_node PRIVATE ${snake_ut_INCLUDE_DIRS})
      add_dependencies(test_sim_instrument_node sim_instrument)
      snake_common_warnings(test_sim_instrument_node)
    endif()
  endif()
endif()
