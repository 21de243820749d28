# ut_imaging: its ROS-free logic goes into snake_ut_core (src/imaging_pipeline.cpp); the node is the only part
# of snake_ut that links roscpp. The ROS packages are found one by one so that snake_ut_core never sees them.
target_sources(snake_ut_core PRIVATE src/imaging_pipeline.cpp)

# REALPATH first: the package may be reached through a symlinked workspace.
get_filename_component(SNAKE_UT_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_UT_REPO_ROOT "${SNAKE_UT_REAL_DIR}/../.." ABSOLUTE)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_imaging_pipeline test/test_imaging_pipeline.cpp TIMEOUT 300)
  if(TARGET test_imaging_pipeline)
    target_link_libraries(test_imaging_pipeline snake_ut_core ${GTEST_MAIN_LIBRARIES})
    target_compile_options(test_imaging_pipeline PRIVATE -O2 -Wall -Wextra)
    target_compile_definitions(test_imaging_pipeline PRIVATE SNAKE_UT_CONFIG_DIR="${SNAKE_UT_REPO_ROOT}/config")
  endif()
endif()
