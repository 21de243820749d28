cmake_minimum_required(VERSION 3.10)
project(snake_ik)

# ROS adapter of the IK solvers in snake_kinematics (roscpp is allowed here; the algorithms stay ROS-free).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(SNAKE_IK_CATKIN_DEPS roscpp pluginlib snake_common snake_kinematics snake_msgs geometry_msgs sensor_msgs)
find_package(catkin REQUIRED COMPONENTS ${SNAKE_IK_CATKIN_DEPS} tf2_eigen)
find_package(Eigen3 REQUIRED NO_MODULE)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_ik_plugins
  CATKIN_DEPENDS ${SNAKE_IK_CATKIN_DEPS}
  DEPENDS EIGEN3
)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})

# One library: the conversions and the three plugins (exported in ik_plugins.xml).
add_library(snake_ik_plugins src/conversions.cpp src/solver_plugins.cpp)
add_dependencies(snake_ik_plugins ${catkin_EXPORTED_TARGETS})
target_link_libraries(snake_ik_plugins ${catkin_LIBRARIES})
snake_common_warnings(snake_ik_plugins)

install(TARGETS snake_ik_plugins
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES ik_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_ik_conversions test/test_conversions.cpp)
  if(TARGET test_ik_conversions)
    target_link_libraries(test_ik_conversions snake_ik_plugins ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
    get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
    target_compile_definitions(test_ik_conversions PRIVATE SNAKE_ARM_YAML="${SNAKE_REPO_ROOT}/config/arm.yaml")
    snake_common_warnings(test_ik_conversions)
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
endif()
