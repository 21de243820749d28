# Optional CUDA backend of the TFM engine (TfmEngineCuda, include/snake_ut/tfm_cuda.h), included from the end of
# CMakeLists.txt. Built only where CMake finds a CUDA compiler (nvcc on PATH, CUDACXX or -DCMAKE_CUDA_COMPILER=;
# scripts/cuda_toolchain.sh installs one from PyPI): then snake_ut_core carries it and defines SNAKE_UT_HAVE_CUDA.
# Elsewhere snake_ut_core carries src/tfm_cuda_unavailable.cpp: the same API, available() false, form() throws.
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 80 90)  # A100, H100
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  # Its own object library (snake_ut_core's GCC flags -Wall, -fno-math-errno are not nvcc options), linked into
  # snake_ut_core whole, with the static CUDA runtime: consumers of snake_ut_core need nothing else.
  find_package(CUDAToolkit REQUIRED)
  add_library(snake_ut_cuda OBJECT src/tfm_cuda.cu)
  set_target_properties(snake_ut_cuda PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(snake_ut_cuda PRIVATE include src ${snake_common_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR}
    ${FFTW3_INCLUDE_DIRS})
  target_compile_options(snake_ut_cuda PRIVATE -O3 -Xcompiler=-Wall,-Wextra)
  target_link_libraries(snake_ut_core PRIVATE snake_ut_cuda CUDA::cudart_static)
  # snake_ut_core was made before the architectures were known (CMP0104: they must not be empty where CUDA links).
  set_target_properties(snake_ut_core PROPERTIES CUDA_ARCHITECTURES "${CMAKE_CUDA_ARCHITECTURES}")
  target_compile_definitions(snake_ut_core PUBLIC SNAKE_UT_HAVE_CUDA)
  message(STATUS "snake_ut: CUDA backend built with ${CMAKE_CUDA_COMPILER} (${CMAKE_CUDA_COMPILER_VERSION}), "
                 "architectures ${CMAKE_CUDA_ARCHITECTURES}")
else()
  target_sources(snake_ut_core PRIVATE src/tfm_cuda_unavailable.cpp)
  message(STATUS "snake_ut: no CUDA compiler found, the CUDA backend is skipped "
                 "(TfmEngineCuda::available() is false; scripts/cuda_toolchain.sh installs nvcc)")
endif()

# GPU benchmark: fps_gpu for 64 and 128 elements into bench/results/tfm_gpu.json (null with the reason without GPU).
add_executable(bench_tfm_cuda bench/bench_tfm_cuda.cpp)
target_compile_options(bench_tfm_cuda PRIVATE ${SNAKE_UT_OPT_FLAGS})
target_link_libraries(bench_tfm_cuda snake_ut_core)
snake_common_warnings(bench_tfm_cuda)
set_target_properties(bench_tfm_cuda PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS bench_tfm_cuda RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_tfm_cuda test/test_tfm_cuda.cpp)
  if(TARGET test_tfm_cuda)
    target_link_libraries(test_tfm_cuda snake_ut_core ${GTEST_MAIN_LIBRARIES})
    target_compile_options(test_tfm_cuda PRIVATE -O2)
    target_compile_definitions(test_tfm_cuda PRIVATE SNAKE_UT_CONFIG_DIR="${SNAKE_UT_CONFIG_DIR}")
    snake_common_warnings(test_tfm_cuda)
  endif()
endif()
