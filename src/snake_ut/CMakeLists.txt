cmake_minimum_required(VERSION 3.10)
project(snake_ut)
# Include paths are given per target (the core library must not see ROS headers), not directory-wide.
#catkin_lint: ignore unused_catkin_include_dirs

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED COMPONENTS snake_common)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED fftw3 fftw3f)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PNG REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_ut_core
  # The ROS packages the node runs with (catkin_lint: what a package finds and runs with is declared here).
  CATKIN_DEPENDS snake_common roscpp sensor_msgs geometry_msgs std_srvs snake_msgs
  DEPENDS YAML_CPP
)

# Portable optimisation only: the AVX2 kernel is chosen at run time (see src/tfm_kernel.cpp), never -march=native.
set(SNAKE_UT_OPT_FLAGS -O3 -fno-math-errno)

add_library(snake_ut_core
  src/models.cpp
  src/fmc.cpp
  src/signal.cpp
  src/ray_tracing.cpp
  src/tfm.cpp
  src/tfm_kernel.cpp
  src/forward_model.cpp
  src/image_analysis.cpp
  src/mfmc.cpp
)
target_include_directories(snake_ut_core PUBLIC include ${snake_common_INCLUDE_DIRS} ${FFTW3_INCLUDE_DIRS}
  PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(snake_ut_core PRIVATE ${HDF5_DEFINITIONS})
target_compile_options(snake_ut_core PRIVATE ${SNAKE_UT_OPT_FLAGS})
target_link_libraries(snake_ut_core PUBLIC ${snake_common_LIBRARIES} ${FFTW3_LIBRARIES} yaml-cpp Threads::Threads
  PRIVATE ${HDF5_C_LIBRARIES})
snake_common_warnings(snake_ut_core)

add_executable(bench_tfm bench/bench_tfm.cpp)
target_compile_options(bench_tfm PRIVATE ${SNAKE_UT_OPT_FLAGS})
target_link_libraries(bench_tfm snake_ut_core)
snake_common_warnings(bench_tfm)
set_target_properties(bench_tfm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# tfm_image: MFMC frames -> TFM image as HDF5 (dataset tfm) and PNG (dB, axes in mm).
add_executable(tfm_image tools/tfm_image.cpp)
target_include_directories(tfm_image PRIVATE src ${HDF5_INCLUDE_DIRS} ${PNG_INCLUDE_DIRS})
target_compile_definitions(tfm_image PRIVATE ${HDF5_DEFINITIONS} ${PNG_DEFINITIONS})
target_compile_options(tfm_image PRIVATE ${SNAKE_UT_OPT_FLAGS})
target_link_libraries(tfm_image snake_ut_core ${HDF5_C_LIBRARIES} ${PNG_LIBRARIES})
snake_common_warnings(tfm_image)
set_target_properties(tfm_image PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

install(TARGETS snake_ut_core bench_tfm tfm_image
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  set(SNAKE_UT_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../config)
  # Cross-tool MFMC check: test/mfmc_h5py.py (Debian's python3-h5py, independent of MfmcWriter / MfmcReader)
  # writes the files our reader reads and checks the files ours writes; generated files go to the build tree.
  set(SNAKE_UT_MFMC_H5PY_DEFINITIONS SNAKE_UT_PYTHON="${PYTHON_EXECUTABLE}"
      SNAKE_UT_MFMC_H5PY="${CMAKE_CURRENT_SOURCE_DIR}/test/mfmc_h5py.py"
      SNAKE_UT_BENCH_TFM_IMAGE="${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_tfm_image.py"
      SNAKE_UT_TEST_DATA_DIR="${CMAKE_CURRENT_BINARY_DIR}/test_data")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/test_data)
  foreach(t test_models test_signal test_tfm test_forward_model test_imaging test_mfmc)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} snake_ut_core ${GTEST_MAIN_LIBRARIES})
      target_compile_options(${t} PRIVATE -O2)
      target_compile_definitions(${t} PRIVATE SNAKE_UT_CONFIG_DIR="${SNAKE_UT_CONFIG_DIR}"
                                               ${SNAKE_UT_MFMC_H5PY_DEFINITIONS})
      snake_common_warnings(${t})
    endif()
  endforeach()
  catkin_add_gtest(test_tfm_image test/test_tfm_image.cpp)
  if(TARGET test_tfm_image)
    add_dependencies(test_tfm_image tfm_image)
    target_include_directories(test_tfm_image PRIVATE ${HDF5_INCLUDE_DIRS} ${PNG_INCLUDE_DIRS})
    target_link_libraries(test_tfm_image snake_ut_core ${HDF5_C_LIBRARIES} ${PNG_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
    target_compile_options(test_tfm_image PRIVATE -O2)
    target_compile_definitions(test_tfm_image PRIVATE ${HDF5_DEFINITIONS}
                               SNAKE_UT_CONFIG_DIR="${SNAKE_UT_CONFIG_DIR}"
                               ${SNAKE_UT_MFMC_H5PY_DEFINITIONS}
                               TFM_IMAGE_EXE="$<TARGET_FILE:tfm_image>")
    snake_common_warnings(test_tfm_image)
  endif()
endif()

# Parts kept in their own files (each optional until it lands): the optional CUDA backend, the instrument
# protocol and client (ROS-free), and the ut_imaging node (the only part that links roscpp).
include(cmake/cuda.cmake OPTIONAL)
include(cmake/instrument.cmake OPTIONAL)
include(cmake/imaging_node.cmake OPTIONAL)
