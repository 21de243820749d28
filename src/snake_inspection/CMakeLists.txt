cmake_minimum_required(VERSION 3.10)
project(snake_inspection)

# ROS-free core library: compounding of TFM images into a specimen-frame volume, C-/B-scans, defect extraction,
# defects.json, the HTML + PNG report (OpenCV for the figures) and the analysis of a stored inspection folder.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS snake_common snake_ut)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_inspection_core
  CATKIN_DEPENDS snake_common snake_ut
  DEPENDS OpenCV YAML_CPP
)

get_filename_component(SNAKE_INSPECTION_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${SNAKE_INSPECTION_REAL_DIR}/../.." ABSOLUTE)

add_library(snake_inspection_core src/volume.cpp src/defects.cpp)
target_include_directories(snake_inspection_core PUBLIC include)
target_include_directories(snake_inspection_core SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(snake_inspection_core PUBLIC ${snake_common_LIBRARIES} ${snake_ut_LIBRARIES}
  PRIVATE ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES})
target_compile_options(snake_inspection_core PRIVATE -O3)
snake_common_warnings(snake_inspection_core)

install(TARGETS snake_inspection_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_volume test_defects)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} snake_inspection_core ${GTEST_MAIN_LIBRARIES})
      snake_common_warnings(${t})
    endif()
  endforeach()
endif()
