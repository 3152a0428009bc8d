# mimic: one image with every component; compose (deploy/) picks the process per service.
#   build (context = the repository root):  docker build -f docker/Dockerfile -t mimic:latest .
#   podman works the same:                  podman build -f docker/Dockerfile -t mimic:latest .
# Stage "build" installs the -dev packages (scripts/deps.sh, build profile), builds mimic in
# Release without tests and installs it to /opt/mimic. Stage "runtime" is a fresh debian:bookworm
# with only the shared libraries those executables link (docker/runtime-packages.sh) plus the ones
# they load at run time, the robot profiles, shipped configs, the recorded CMU motion, Fast DDS's
# discovery server and the entry point that applies the deployment's DDS settings.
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
 && cp /usr/bin/fast-discovery-server /opt/mimic/bin/ \
 && install -m 0755 /src/docker/entrypoint.sh /opt/mimic/bin/mimic-entrypoint \
 && /src/docker/runtime-packages.sh /opt/mimic/bin > /opt/mimic/share/mimic/runtime-packages.txt \
 && mkdir -p /opt/mimic/share/mimic/motion \
 && cp /usr/share/assimp/models/BVH/01_01.bvh /usr/share/assimp/models/BVH/01_nn.bvh.source.txt \
       /opt/mimic/share/mimic/motion/

FROM ${BASE} AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /opt/mimic /opt/mimic
# libosmesa6: the simulated robot's offscreen camera (loaded with dlopen, so not in the list)
RUN apt-get update -qq \
 && xargs -a /opt/mimic/share/mimic/runtime-packages.txt apt-get install -y -qq --no-install-recommends libosmesa6 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /usr/share/doc/* /usr/share/man/* \
 && mkdir -p /usr/share/assimp/models/BVH \
 && ln -s /opt/mimic/share/mimic/motion/01_01.bvh /usr/share/assimp/models/BVH/01_01.bvh \
 && useradd --system --create-home --home-dir /var/lib/mimic mimic
ENV PATH=/opt/mimic/bin:$PATH \
    MIMIC_ROBOTS_DIR=/opt/mimic/share/mimic/robots
USER mimic
WORKDIR /var/lib/mimic
# DDS settings from the environment (docker/entrypoint.sh); every executable answers --help
ENTRYPOINT ["/opt/mimic/bin/mimic-entrypoint"]
CMD ["mimic", "--help"]
