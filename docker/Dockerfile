# Image for the robot's industrial PC: Debian 12 + the workspace's own setup script + a Release build.
# Build from the repository root:   docker build -f docker/Dockerfile -t snake-inspect .
# Run the simulated inspection:      docker run --rm -it snake-inspect
# On the robot (CAN + instrument):   docker run --rm -it --network host --privileged snake-inspect <command>
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive LANG=C.UTF-8
WORKDIR /opt/snake_ws

# Dependencies first, from the same package lists a developer machine uses, so this layer caches.
COPY scripts/ scripts/
RUN scripts/setup.sh && rm -rf /var/lib/apt/lists/*

COPY . .
RUN rm -rf build devel && scripts/build.sh

COPY docker/entrypoint.sh /entrypoint.sh
ENTRYPOINT ["/entrypoint.sh"]
CMD ["scripts/demo.sh"]
