# Image for the robot's industrial PC: Debian 12 and the workspace's install space (what `catkin_make install`
# gives, the same tree scripts/test_install.sh tests), in two stages:
#   builder  the same setup script a developer machine uses (scripts/setup.sh), a Release build, the install space
#            in /opt/snake, and the list of Debian packages it runs with (docker/runtime_packages.sh)
#   runtime  Debian 12 with only those packages and /opt/snake: no sources, no build tree, no compilers
# Build from the repository root:   docker build -f docker/Dockerfile -t snake-inspect .
# Run the simulated inspection:      docker run --rm -it -v "$PWD/output:/data/output" snake-inspect
# On the robot (CAN, instrument):    docker run --rm -it --network host snake-inspect roslaunch snake_bringup robot.launch
#   --network host reaches the host's SocketCAN interfaces (can0, can1; brought up on the host) and the instrument;
#   the RealSense camera needs realsense2_camera in the image (README "Deployment") and --privileged -v /dev:/dev,
#   or camera:=false.

FROM debian:12 AS builder
ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
WORKDIR /src
# Dependencies first, from the same package lists a developer machine uses, so this layer caches.
COPY scripts/ scripts/
RUN scripts/setup.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build devel install \
 && scripts/build.sh install -DCMAKE_INSTALL_PREFIX=/opt/snake -DCATKIN_ENABLE_TESTING=OFF \
 && docker/runtime_packages.sh /opt/snake > /opt/runtime-packages.txt \
 && cat /opt/runtime-packages.txt

FROM debian:12 AS runtime
ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
COPY --from=builder /opt/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && xargs -a /tmp/runtime-packages.txt apt-get install -y --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt
COPY --from=builder /opt/snake /opt/snake
COPY docker/entrypoint.sh /entrypoint.sh
# Outputs of the demo go to /data/output (mount it to keep them).
WORKDIR /data
ENTRYPOINT ["/entrypoint.sh"]
CMD ["/opt/snake/lib/snake_bringup/demo.sh"]
