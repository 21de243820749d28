cmake_minimum_required(VERSION 3.10)
project(snake_can)

# ROS-free core library: only the C++ standard library and Linux headers (linux/can.h).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED)
find_package(Threads REQUIRED)
# Only its CMake helper snake_common_warnings() (-Wall -Wextra, -Werror in CI); the library links nothing of it.
find_package(snake_common REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_can
)

file(GLOB SNAKE_CAN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(snake_can ${SNAKE_CAN_SOURCES})
target_include_directories(snake_can PUBLIC include)
target_link_libraries(snake_can PUBLIC Threads::Threads)
snake_common_warnings(snake_can)

install(TARGETS snake_can
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Every test/test_*.cpp is one gtest target of the same name.
  file(GLOB SNAKE_CAN_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/test_*.cpp")
  foreach(test_source ${SNAKE_CAN_TESTS})
    get_filename_component(test_name ${test_source} NAME_WE)
    catkin_add_gtest(${test_name} ${test_source})
    if(TARGET ${test_name})
      target_link_libraries(${test_name} snake_can ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${test_name})
    endif()
  endforeach()
endif()
