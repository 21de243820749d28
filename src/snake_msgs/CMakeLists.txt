cmake_minimum_required(VERSION 3.10)
project(snake_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs sensor_msgs trajectory_msgs
  actionlib_msgs)

file(GLOB _msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
file(GLOB _srvs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
file(GLOB _actions RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/action ${CMAKE_CURRENT_SOURCE_DIR}/action/*.action)
add_message_files(FILES ${_msgs})
add_service_files(FILES ${_srvs})
add_action_files(FILES ${_actions})
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs trajectory_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs trajectory_msgs actionlib_msgs)

# genpy installs the devel space's Python package with the byte code it compiles there, which names devel/ paths
# (tracebacks would point into the build tree): the install space keeps the sources only; Python compiles its own.
# DESTDIR is read when the install runs (staged installs), not at configure time.
#catkin_lint: ignore_once env_var
install(CODE "file(GLOB_RECURSE _pyc \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION}/*.pyc\")
if(_pyc)
  file(REMOVE \${_pyc})
endif()")
