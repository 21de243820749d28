cmake_minimum_required(VERSION 3.10)
project(snake_inspection)

# ROS-free core library: compounding of TFM images into a specimen-frame volume, C-/B-scans, defect extraction,
# defects.json, the HTML + PNG report (OpenCV for the figures) and the analysis of a stored inspection folder.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The node (nodes/): roscpp, actionlib, the action and message packages, diagnostics; the core stays ROS-free.
set(SNAKE_INSPECTION_NODE_DEPS roscpp actionlib diagnostic_updater geometry_msgs move_base_msgs sensor_msgs snake_msgs std_srvs
  tf2_ros)
find_package(catkin REQUIRED COMPONENTS snake_common snake_ut ${SNAKE_INSPECTION_NODE_DEPS})
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_inspection_core
  CATKIN_DEPENDS snake_common snake_ut ${SNAKE_INSPECTION_NODE_DEPS}
  DEPENDS OpenCV YAML_CPP
)

get_filename_component(SNAKE_INSPECTION_REAL_DIR "${CMAKE_CURRENT_SOURCE_DIR}" REALPATH)
get_filename_component(SNAKE_REPO_ROOT "${SNAKE_INSPECTION_REAL_DIR}/../.." ABSOLUTE)

add_library(snake_inspection_core src/volume.cpp src/defects.cpp src/figures.cpp src/analysis.cpp
  src/mission.cpp)
target_include_directories(snake_inspection_core PUBLIC include)
target_include_directories(snake_inspection_core SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(snake_inspection_core PUBLIC ${snake_common_LIBRARIES} ${snake_ut_LIBRARIES}
  PRIVATE ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES})
target_compile_options(snake_inspection_core PRIVATE -O3)
snake_common_warnings(snake_inspection_core)

# inspection_offline: volume, defects and report again from a stored inspection folder (no ROS master).
add_executable(inspection_offline tools/inspection_offline.cpp)
target_link_libraries(inspection_offline snake_inspection_core)
target_compile_options(inspection_offline PRIVATE -O3)
snake_common_warnings(inspection_offline)
set_target_properties(inspection_offline PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# Node inspection_executive: the Inspect action over move_base, capture, arm_motion and ut_imaging.
add_executable(inspection_executive nodes/inspection_executive.cpp)
add_dependencies(inspection_executive ${catkin_EXPORTED_TARGETS})
target_link_libraries(inspection_executive snake_inspection_core ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
snake_common_warnings(inspection_executive)

install(TARGETS snake_inspection_core inspection_offline inspection_executive
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/render_report.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_volume test_defects test_analysis test_mission)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} snake_inspection_core ${GTEST_MAIN_LIBRARIES} ${YAML_CPP_LIBRARIES})
      target_compile_definitions(${t} PRIVATE SNAKE_INSPECTION_ANALYSIS_YAML="${SNAKE_REPO_ROOT}/config/inspection_analysis.yaml"
        SNAKE_INSPECTION_ANALYSIS_PIPE_YAML="${SNAKE_REPO_ROOT}/config/inspection_analysis_pipe.yaml"
        SNAKE_INSPECTION_MISSION_YAML="${SNAKE_REPO_ROOT}/config/inspection_mission.yaml")
      snake_common_warnings(${t})
    endif()
  endforeach()
  # The offline tool on a folder this test writes: frames synthesised by the instrument emulator's probe view
  # (snake_sim's library, not exported: a target of the same catkin_make project) over plate_behind_wall's defects,
  # imaged and stored by snake_ut's pipeline, analysed online, then by inspection_offline.
  if(TARGET snake_sim_instrument)
    catkin_add_gtest(test_offline test/test_offline.cpp TIMEOUT 600)
    if(TARGET test_offline)
      add_dependencies(test_offline inspection_offline)
      target_link_libraries(test_offline snake_inspection_core snake_sim_instrument ${GTEST_MAIN_LIBRARIES})
      target_compile_definitions(test_offline PRIVATE
        SNAKE_INSPECTION_ANALYSIS_YAML="${SNAKE_REPO_ROOT}/config/inspection_analysis.yaml"
        SNAKE_SCENES_DIR="${SNAKE_REPO_ROOT}/config/scenes" SNAKE_TFM_YAML="${SNAKE_REPO_ROOT}/config/tfm.yaml"
        SNAKE_PROBE_YAML="${SNAKE_REPO_ROOT}/config/probe_5l64.yaml"
        SNAKE_INSPECTION_OFFLINE="$<TARGET_FILE:inspection_offline>")
      snake_common_warnings(test_offline)
    endif()
  else()
    message(STATUS "snake_inspection: snake_sim's instrument library not in this workspace: test_offline not built")
  endif()
  # The mission in sim.launch (vision + inspection): servo goal refused, cancel during the insertion, the folder.
  find_package(rostest REQUIRED)
  add_rostest(test/inspection_sim.test DEPENDENCIES inspection_executive)
  # A short mission on pipe_girth_weld (a region round the weld's hole): an instrument drop mid-scan, the defect
  # list against the scene, the end effector never bottomed out, inspection_offline on the folder.
  add_rostest(test/inspection_pipe.test DEPENDENCIES inspection_executive inspection_offline)
endif()
