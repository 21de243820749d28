# ut_imaging: its ROS-free logic goes into snake_ut_core (src/imaging_pipeline.cpp, src/acquisition_workflow.cpp);
# the node is the only part of snake_ut that links roscpp. The ROS packages are found one by one so that
# snake_ut_core never sees them.
target_sources(snake_ut_core PRIVATE src/imaging_pipeline.cpp src/acquisition_workflow.cpp)

# REALPATH first: the package may be reached through a symlinked workspace.
get_filename_component(SNAKE_UT_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_UT_REPO_ROOT "${SNAKE_UT_REAL_DIR}/../.." ABSOLUTE)

find_package(roscpp REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_srvs REQUIRED)
find_package(tf2 REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(diagnostic_updater REQUIRED)
find_package(snake_msgs REQUIRED)
set(UT_IMAGING_ROS_INCLUDE_DIRS ${roscpp_INCLUDE_DIRS} ${sensor_msgs_INCLUDE_DIRS} ${geometry_msgs_INCLUDE_DIRS}
  ${std_srvs_INCLUDE_DIRS} ${tf2_INCLUDE_DIRS} ${tf2_ros_INCLUDE_DIRS} ${diagnostic_updater_INCLUDE_DIRS}
  ${snake_msgs_INCLUDE_DIRS})
set(UT_IMAGING_ROS_LIBRARIES ${roscpp_LIBRARIES} ${tf2_ros_LIBRARIES} ${tf2_LIBRARIES}
  ${diagnostic_updater_LIBRARIES})

add_executable(ut_imaging nodes/ut_imaging.cpp)
target_include_directories(ut_imaging PRIVATE ${UT_IMAGING_ROS_INCLUDE_DIRS})
target_link_libraries(ut_imaging snake_ut_core ${UT_IMAGING_ROS_LIBRARIES})
snake_common_warnings(ut_imaging)
add_dependencies(ut_imaging ${snake_msgs_EXPORTED_TARGETS})
set_target_properties(ut_imaging PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS ut_imaging RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_imaging_pipeline test/test_imaging_pipeline.cpp TIMEOUT 300)
  if(TARGET test_imaging_pipeline)
    target_link_libraries(test_imaging_pipeline snake_ut_core ${GTEST_MAIN_LIBRARIES})
    target_compile_options(test_imaging_pipeline PRIVATE -O2)
    target_compile_definitions(test_imaging_pipeline PRIVATE SNAKE_UT_CONFIG_DIR="${SNAKE_UT_REPO_ROOT}/config")
    snake_common_warnings(test_imaging_pipeline)
  endif()
  # The workflow of the node without ROS, against the fake instrument of test/fake_instrument.h.
  catkin_add_gtest(test_acquisition_workflow test/test_acquisition_workflow.cpp TIMEOUT 300)
  if(TARGET test_acquisition_workflow)
    target_link_libraries(test_acquisition_workflow snake_ut_core ${GTEST_MAIN_LIBRARIES})
    target_compile_options(test_acquisition_workflow PRIVATE -O2)
    target_compile_definitions(test_acquisition_workflow PRIVATE SNAKE_UT_TEST_DIR="${SNAKE_UT_REAL_DIR}/test")
    snake_common_warnings(test_acquisition_workflow)
  endif()
  # rostests: the test process is the instrument (test_ut_imaging_node.cpp); one .test per behaviour.
  find_package(rostest REQUIRED)
  add_rostest_gtest(test_ut_imaging_node test/ut_imaging_acquire.test test/test_ut_imaging_node.cpp)
  if(TARGET test_ut_imaging_node)
    target_include_directories(test_ut_imaging_node PRIVATE ${UT_IMAGING_ROS_INCLUDE_DIRS})
    target_link_libraries(test_ut_imaging_node snake_ut_core ${UT_IMAGING_ROS_LIBRARIES} ${GTEST_LIBRARIES})
    target_compile_definitions(test_ut_imaging_node PRIVATE SNAKE_UT_TEST_DIR="${SNAKE_UT_REAL_DIR}/test"
                               UT_IMAGING_EXE="$<TARGET_FILE:ut_imaging>")
    add_dependencies(test_ut_imaging_node ut_imaging ${snake_msgs_EXPORTED_TARGETS})
    snake_common_warnings(test_ut_imaging_node)
    add_rostest(test/ut_imaging_reconnect.test DEPENDENCIES test_ut_imaging_node ut_imaging)
    add_rostest(test/ut_imaging_bad_input.test DEPENDENCIES test_ut_imaging_node ut_imaging)
    add_rostest(test/ut_imaging_no_tf.test DEPENDENCIES test_ut_imaging_node ut_imaging)
  endif()
endif()
