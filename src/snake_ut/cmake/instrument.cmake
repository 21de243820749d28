# Instrument protocol and client (ROS-free, part of snake_ut_core), their gtests and the libFuzzer target of the
# stream parser. Included from CMakeLists.txt.
target_sources(snake_ut_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/../src/instrument_protocol.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/instrument_client.cpp)

if(CATKIN_ENABLE_TESTING)
  foreach(t test_instrument_protocol test_instrument_client)
    catkin_add_gtest(${t} test/${t}.cpp TIMEOUT 120)
    if(TARGET ${t})
      target_link_libraries(${t} snake_ut_core ${GTEST_MAIN_LIBRARIES})
      target_compile_options(${t} PRIVATE -O2)
      snake_common_warnings(${t})
    endif()
  endforeach()

  # libFuzzer needs clang: probe it once (clang++-14 -fsanitize=fuzzer,address,undefined) and build the fuzzer
  # with it outside the gcc build. test_instrument_fuzz runs it bounded and skips, saying why, where it is absent.
  set(SNAKE_UT_FUZZ_DIR ${CMAKE_CURRENT_BINARY_DIR}/instrument_fuzz)
  set(SNAKE_UT_FUZZER "")
  set(SNAKE_UT_FUZZ_SKIP "no clang++ (clang-14 and libclang-rt-14-dev) found")
  find_program(SNAKE_UT_CLANGXX NAMES clang++-14 clang++)
  if(SNAKE_UT_CLANGXX)
    file(MAKE_DIRECTORY ${SNAKE_UT_FUZZ_DIR})
    file(WRITE ${SNAKE_UT_FUZZ_DIR}/probe.cpp
      "#include <cstddef>\n#include <cstdint>\n"
      "extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n")
    execute_process(
      COMMAND ${SNAKE_UT_CLANGXX} -fsanitize=fuzzer,address,undefined ${SNAKE_UT_FUZZ_DIR}/probe.cpp
              -o ${SNAKE_UT_FUZZ_DIR}/probe
      RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_VARIABLE probe_error)
    # The parser throws snake_common::OptionsError (AcquisitionConfig::validate): its source is built in too.
    if(TARGET snake_common)
      get_target_property(snake_common_dir snake_common SOURCE_DIR)
    endif()
    if(probe_result EQUAL 0 AND NOT snake_common_dir)
      set(SNAKE_UT_FUZZ_SKIP "snake_common is not built in this workspace (its options.cpp is needed)")
    elseif(probe_result EQUAL 0)
      set(SNAKE_UT_FUZZER ${SNAKE_UT_FUZZ_DIR}/fuzz_instrument_parser)
      set(fuzz_sources
        ${CMAKE_CURRENT_LIST_DIR}/../test/fuzz/fuzz_instrument_parser.cpp
        ${CMAKE_CURRENT_LIST_DIR}/../src/instrument_protocol.cpp
        ${CMAKE_CURRENT_LIST_DIR}/../src/fmc.cpp
        ${snake_common_dir}/src/options.cpp)
      add_custom_command(OUTPUT ${SNAKE_UT_FUZZER}
        COMMAND ${SNAKE_UT_CLANGXX} -std=c++17 -g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
                -fno-sanitize-recover=all -I${CMAKE_CURRENT_LIST_DIR}/../include -I${snake_common_dir}/include
                ${fuzz_sources} -lyaml-cpp -o ${SNAKE_UT_FUZZER}
        DEPENDS ${fuzz_sources} ${CMAKE_CURRENT_LIST_DIR}/../include/snake_ut/instrument_protocol.h
        COMMENT "Building the instrument parser fuzzer with ${SNAKE_UT_CLANGXX}")
      add_custom_target(snake_ut_fuzz_instrument_parser DEPENDS ${SNAKE_UT_FUZZER})
      set(SNAKE_UT_FUZZ_SKIP "")
    else()
      set(SNAKE_UT_FUZZ_SKIP "${SNAKE_UT_CLANGXX} cannot link -fsanitize=fuzzer (install libclang-rt-14-dev)")
    endif()
  endif()
  catkin_add_gtest(test_instrument_fuzz test/test_instrument_fuzz.cpp TIMEOUT 300)
  if(TARGET test_instrument_fuzz)
    target_link_libraries(test_instrument_fuzz ${GTEST_MAIN_LIBRARIES})
    snake_common_warnings(test_instrument_fuzz)
    target_compile_definitions(test_instrument_fuzz PRIVATE
      SNAKE_UT_FUZZER="${SNAKE_UT_FUZZER}" SNAKE_UT_FUZZ_SKIP="${SNAKE_UT_FUZZ_SKIP}"
      SNAKE_UT_FUZZ_CORPUS="${CMAKE_CURRENT_LIST_DIR}/../test/fuzz_corpus"
      SNAKE_UT_FUZZ_WORK="${SNAKE_UT_FUZZ_DIR}/work")
    if(TARGET snake_ut_fuzz_instrument_parser)
      add_dependencies(test_instrument_fuzz snake_ut_fuzz_instrument_parser)
    endif()
  endif()
endif()
