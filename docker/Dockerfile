# mimic images: one build, three runtime targets; compose (deploy/) picks the process per service.
#   docker build -f docker/Dockerfile --target operator -t localhost/mimic-operator:latest .
#   docker build -f docker/Dockerfile --target robot    -t localhost/mimic-robot:latest .
#   docker build -f docker/Dockerfile                   -t localhost/mimic:latest .   # full
#   (context = the repository root; podman build takes the same arguments)
# Stage "build" installs the -dev packages (scripts/deps.sh, build profile), builds mimic in
# Release without tests, installs it and stages each target (docker/stage.sh): the target's
# executables plus the Debian packages owning the shared libraries they link or dlopen. The
# runtime targets are a fresh debian:bookworm with only those, the robot profiles, shipped
# configs, the recorded CMU motion, Fast DDS's discovery server and the entry point that applies
# the deployment's DDS settings (docker/stage-tree.sh). A host that has built mimic already skips
# the compile: stage its install tree with docker/stage-tree.sh and pass that folder as the build
# stage, `--build-context build=DIR` (podman >= 4.3, docker buildx); tests/deploy --from-build.
#   operator  suit / replay gateway, retargeter, viewer, RGB-D + pose, headset, gamepads, tools
#   robot     safety filter, robot adapter (simulated robot + camera), stereo splitter, tools
#   full      everything, also camera_gateway (OpenCV videoio: ffmpeg, GStreamer, GDAL)
ARG BASE=debian:bookworm

FROM ${BASE} AS build
ENV DEBIAN_FRONTEND=noninteractive
COPY scripts/deps.sh /src/scripts/deps.sh
RUN MIMIC_DEPS=build /src/scripts/deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
ARG JOBS=0
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMIMIC_BUILD_TESTS=OFF \
      -DMIMIC_BUILD_BENCH=OFF -DCMAKE_INSTALL_PREFIX=/opt/mimic \
 && if [ "$JOBS" -gt 0 ]; then cmake --build /build -j "$JOBS"; else cmake --build /build; fi \
 && cmake --install /build --strip \
 && /src/docker/stage-tree.sh /src /opt/mimic /

# What every target shares: the user, paths, the entry point.
FROM ${BASE} AS runtime-base
ENV DEBIAN_FRONTEND=noninteractive \
    PATH=/opt/mimic/bin:$PATH \
    MIMIC_ROBOTS_DIR=/opt/mimic/share/mimic/robots
RUN useradd --system --create-home --home-dir /var/lib/mimic mimic \
 && install -d -o mimic -g mimic -m 0750 /var/lib/mimic/state \
 && mkdir -p /usr/share/assimp/models/BVH \
 && ln -s /opt/mimic/share/mimic/motion/01_01.bvh /usr/share/assimp/models/BVH/01_01.bvh
WORKDIR /var/lib/mimic
# the persisted e-stop latch (docs/safety.md); compose mounts a named volume here, initialised
# from this directory (owner mimic)
ENV MIMIC_STATE_DIR=/var/lib/mimic/state
# DDS settings from the environment (docker/entrypoint.sh); every executable answers --help
ENTRYPOINT ["/opt/mimic/bin/mimic-entrypoint"]
CMD ["mimic", "--help"]

FROM runtime-base AS operator
COPY --from=build /stage/operator /opt/mimic
RUN /opt/mimic/share/mimic/install-runtime.sh
USER mimic

FROM runtime-base AS robot
COPY --from=build /stage/robot /opt/mimic
RUN /opt/mimic/share/mimic/install-runtime.sh
USER mimic

# last, so a plain `docker build` gives the full image
FROM runtime-base AS full
COPY --from=build /stage/full /opt/mimic
RUN /opt/mimic/share/mimic/install-runtime.sh
USER mimic
