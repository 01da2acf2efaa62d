# cfsim in containers (README "Docker"). Debian 12 and the Debian packages
# ./cfsim installs. Build from the repository root:
#   docker build -f docker/Dockerfile -t cfsim:local .
# Stage "build" compiles; stage "runtime" (the image) has the programs, their runtime
# libraries, the built-in scenarios and the Cyclone configuration templates, and no compiler.

FROM debian:12 AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      build-essential cmake pkg-config cyclonedds-dev cyclonedds-tools libbullet-dev \
      libcbor-dev libyaml-dev libcairo2-dev libusb-1.0-0-dev libfastrtps-dev fastddsgen libzstd-dev \
 && rm -rf /var/lib/apt/lists/*
# The source sits where the runtime image keeps its data: the programs find qos/*.xml.in, and
# by default the scenarios, through this compiled-in source path (CFS_SOURCE_DIR).
WORKDIR /opt/cfsim
COPY CMakeLists.txt ./
COPY idl/ idl/
COPY services/ services/
COPY clients/ clients/
COPY qos/ qos/
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCFSIM_TESTS=OFF \
 && cmake --build build -j "$(nproc)"

FROM debian:12 AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libddsc0debian libbullet3.24 libcbor0.8 libyaml-0-2 libcairo2 libusb-1.0-0 \
      libfastrtps2.9 libfastcdr1 openssl libzstd1 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/cfsim/build/bin/ /opt/cfsim/bin/
COPY qos/lan.xml.in qos/loopback.xml.in /opt/cfsim/qos/
COPY services/scenarios/ /opt/cfsim/services/scenarios/
COPY docker/hosts /opt/cfsim/docker/hosts
ENV PATH=/opt/cfsim/bin:$PATH \
    CFSIM_SCENARIO_DIR=/opt/cfsim/services/scenarios
WORKDIR /out
CMD ["cfsim-launch", "--help"]
