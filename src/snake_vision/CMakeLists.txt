cmake_minimum_required(VERSION 3.10)
project(snake_vision)

# ROS-free core library (Eigen, snake_common's options reader, snake_kinematics' cubic B-spline basis): the part's
# B-spline surface and the scan plan over it.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The nodes (nodes/): roscpp, actionlib, tf2, pcl_conversions, diagnostics; the core stays ROS-free.
set(SNAKE_VISION_NODE_DEPS roscpp actionlib diagnostic_updater geometry_msgs pcl_conversions rosbag_storage sensor_msgs
  snake_msgs std_srvs tf2_eigen tf2_ros visualization_msgs)
find_package(catkin REQUIRED COMPONENTS snake_common snake_kinematics snake_world ${SNAKE_VISION_NODE_DEPS})
find_package(Eigen3 REQUIRED NO_MODULE)
# PCL: registration, filters, segmentation, PCD files; OpenCV: cv::calibrateHandEye (calib3d) only.
find_package(PCL 1.10 REQUIRED COMPONENTS common io filters features kdtree search registration sample_consensus
  segmentation)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES snake_vision_core snake_vision_ros
  CATKIN_DEPENDS snake_common snake_kinematics ${SNAKE_VISION_NODE_DEPS}
  DEPENDS EIGEN3 PCL OpenCV
)

get_filename_component(SNAKE_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_library(snake_vision_core src/surface.cpp src/scan_plan.cpp src/vision_options.cpp src/registration.cpp
  src/segmentation.cpp src/capture_io.cpp src/hand_eye.cpp src/capture_options.cpp src/pose_tracker.cpp
  src/servo_correction.cpp src/servo_node_options.cpp src/plane_refine.cpp src/part_model.cpp)
target_include_directories(snake_vision_core PUBLIC include)
target_include_directories(snake_vision_core SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS}
  ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(snake_vision_core PUBLIC ${PCL_DEFINITIONS})
# OpenMP: the views are prepared (voxel filter, covariances) in parallel.
find_package(OpenMP REQUIRED)
target_link_libraries(snake_vision_core PUBLIC ${snake_common_LIBRARIES} ${snake_kinematics_LIBRARIES} ${PCL_LIBRARIES}
  PRIVATE ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
snake_common_warnings(snake_vision_core)
# GCC 12 reports false -Warray-bounds inside Eigen's SSE loads instantiated by PCL's ICP templates.
set_source_files_properties(src/registration.cpp src/pose_tracker.cpp src/plane_refine.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")

# make bench-vision: the simulator's camera renders the views (snake_world), no ROS master.
add_executable(bench_vision bench/bench_vision.cpp)
target_link_libraries(bench_vision snake_vision_core ${snake_world_LIBRARIES})
snake_common_warnings(bench_vision)

# The ROS side of a capture (capture_ros.h): the capture node's messages, a recorded bag of a capture read back.
add_library(snake_vision_ros nodes/capture_ros.cpp)
add_dependencies(snake_vision_ros ${catkin_EXPORTED_TARGETS})
target_link_libraries(snake_vision_ros PUBLIC snake_vision_core ${catkin_LIBRARIES})
snake_common_warnings(snake_vision_ros)

# Re-runs a capture's registration from its files (PCD per view + poses.txt) or from a recorded bag (--bag).
add_executable(vision_offline src/vision_offline.cpp)
target_link_libraries(vision_offline snake_vision_ros)
snake_common_warnings(vision_offline)

# Node capture: CaptureScene action (move, settle, average, register, merge, files) and the part model.
add_executable(capture nodes/capture.cpp)
add_dependencies(capture ${catkin_EXPORTED_TARGETS})
target_link_libraries(capture snake_vision_ros ${catkin_LIBRARIES})
snake_common_warnings(capture)

# Node visual_servo: pose tracking of the live clouds against the part model, ~servo_to (ServoTo) through move_tool.
add_executable(visual_servo nodes/visual_servo.cpp)
add_dependencies(visual_servo ${catkin_EXPORTED_TARGETS})
target_link_libraries(visual_servo snake_vision_core ${catkin_LIBRARIES})
snake_common_warnings(visual_servo)
set_source_files_properties(nodes/visual_servo.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")

install(TARGETS snake_vision_core snake_vision_ros bench_vision vision_offline capture visual_servo
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_surface test_scan_plan test_registration test_capture_io test_segmentation test_hand_eye
      test_capture_options test_pose_tracker test_servo_correction)
    catkin_add_gtest(${t} test/${t}.cpp)
    if(TARGET ${t})
      target_link_libraries(${t} snake_vision_core ${GTEST_MAIN_LIBRARIES})
      target_compile_definitions(${t} PRIVATE SNAKE_VISION_CONFIG="${SNAKE_REPO_ROOT}/config/vision.yaml"
        SNAKE_VISION_CAPTURE_CONFIG="${SNAKE_REPO_ROOT}/config/vision_capture.yaml"
        SNAKE_VISION_SERVO_CONFIG="${SNAKE_REPO_ROOT}/config/visual_servo.yaml"
        SNAKE_VISION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
      snake_common_warnings(${t})
    endif()
  endforeach()
  # A recorded bag of one capture in sim.launch (test/data/capture_plate.bag) registered and modelled again.
  catkin_add_gtest(test_capture_bag test/test_capture_bag.cpp)
  if(TARGET test_capture_bag)
    target_link_libraries(test_capture_bag snake_vision_ros ${GTEST_MAIN_LIBRARIES})
    target_compile_definitions(test_capture_bag PRIVATE SNAKE_VISION_CONFIG="${SNAKE_REPO_ROOT}/config/vision.yaml"
      SNAKE_VISION_CAPTURE_CONFIG="${SNAKE_REPO_ROOT}/config/vision_capture.yaml"
      SNAKE_VISION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
    snake_common_warnings(test_capture_bag)
  endif()
  # In sim.launch (plate_behind_wall): a 3-view capture through arm_motion, merged cloud on the true plate.
  find_package(rostest REQUIRED)
  add_rostest(test/vision_capture.test DEPENDENCIES capture)
  # In sim.launch: capture, insertion, servo_to against sim/probe_pose, the camera cut off mid-servo.
  add_rostest(test/servo_sim.test DEPENDENCIES capture visual_servo)
  add_rostest(test/vision_capture_pipe.test DEPENDENCIES capture)
endif()
