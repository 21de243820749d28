cmake_minimum_required(VERSION 3.10)
project(snake_bringup)

# No code: this package owns the system's launch files, configuration and robot description, which the product's
# layout keeps at the repository root (launch/, config/, urdf/), and the operator scripts of scripts/. The package's
# launch, config, urdf and scripts are links to those folders, so `roslaunch snake_bringup sim.launch` works from the
# devel space as from an install space.
find_package(catkin REQUIRED)
catkin_package()

# Side by side under share/snake_bringup, as at the repository root: the launch files find their files with
# $(dirname)/../config/... and $(dirname)/../urdf/..., the same in the source tree and in the install space.
# ("DIR/./" installs the linked folder's contents; "DIR/" would install the link itself.)
install(DIRECTORY config/./ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/config)
install(DIRECTORY launch/./ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/launch)
install(DIRECTORY urdf/./ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/urdf)

# Operator scripts, in lib/snake_bringup: the demo and its helpers (the launch session library it sources, status
# report, a trajectory, an ultrasonic acquisition). Development scripts (setup, build, tests, URDF generation) stay in
# the source tree.
catkin_install_python(PROGRAMS scripts/demo_acquire.py scripts/demo_move.py scripts/sim_status.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/demo.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/sim_session.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})  # sourced by demo.sh
