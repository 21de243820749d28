cmake_minimum_required(VERSION 3.10)
project(snake_kinematics)

# ROS-free core library: Eigen, yaml-cpp and snake_common's options reader only.  KDL / kdl_parser / urdf are used by the tests and by
# the bench_ik program to compare against an independent implementation built from urdf/snake.urdf.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED)
# The strict options reader (core library only, no ROS) and snake_common_warnings().
find_package(snake_common REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(kdl_parser REQUIRED)
find_package(urdf REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_kinematics
  DEPENDS EIGEN3 YAML_CPP
)

# Files shipped at the repository root, found relative to this package (never absolute paths).
get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(SNAKE_ARM_YAML "${SNAKE_REPO_ROOT}/config/arm.yaml")
set(SNAKE_URDF "${SNAKE_REPO_ROOT}/urdf/snake.urdf")

# Every src/*.cpp belongs to the library (CONFIGURE_DEPENDS: a new file is picked up without editing this file).
file(GLOB SNAKE_KINEMATICS_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(snake_kinematics ${SNAKE_KINEMATICS_SOURCES})
target_include_directories(snake_kinematics PUBLIC include)
# SYSTEM: GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's eigen-solver.
target_include_directories(snake_kinematics SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(snake_kinematics PUBLIC snake_common ${YAML_CPP_LIBRARIES})
snake_common_warnings(snake_kinematics)

# Comparison helpers against KDL (tests and bench only).
set(SNAKE_KDL_INCLUDE_DIRS ${orocos_kdl_INCLUDE_DIRS} ${kdl_parser_INCLUDE_DIRS} ${urdf_INCLUDE_DIRS})
set(SNAKE_KDL_LIBRARIES ${orocos_kdl_LIBRARIES} ${kdl_parser_LIBRARIES} ${urdf_LIBRARIES})

# bench_ik: every bench/*.cpp is part of it, so another solver registers itself from a file of its own
# (see bench/bench_solvers.h).
file(GLOB SNAKE_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp")
if(SNAKE_BENCH_SOURCES)
  add_executable(bench_ik ${SNAKE_BENCH_SOURCES})
  target_include_directories(bench_ik PRIVATE bench test ${SNAKE_KDL_INCLUDE_DIRS})
  target_link_libraries(bench_ik snake_kinematics ${SNAKE_KDL_LIBRARIES})
  snake_common_warnings(bench_ik)
  install(TARGETS bench_ik RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(TARGETS snake_kinematics
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Every test/test_*.cpp is one gtest target of the same name (gtest_main supplies main() unless the test
  # defines its own); test/*.h are shared test helpers.
  file(GLOB SNAKE_KINEMATICS_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cpp")
  foreach(test_source ${SNAKE_KINEMATICS_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    catkin_add_gtest(${test_name} ${test_source})
    if(TARGET ${test_name})
      target_include_directories(${test_name} PRIVATE test ${SNAKE_KDL_INCLUDE_DIRS})
      target_link_libraries(${test_name} snake_kinematics ${SNAKE_KDL_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${test_name})
      target_compile_definitions(${test_name} PRIVATE
        SNAKE_ARM_YAML="${SNAKE_ARM_YAML}" SNAKE_URDF="${SNAKE_URDF}"
        SNAKE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
    endif()
  endforeach()
endif()
