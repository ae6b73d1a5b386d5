# flockmap's container image: a build stage that installs and builds exactly as on a bare
# machine (scripts/deps.sh, then CMake), and a small runtime image with the four binaries, the
# discovery server, scenarios/ and the shared libraries they load, without the build tree.
#
# Build from the repository's root (scripts/images.sh does it, with podman):
#   podman build -f docker/Dockerfile -t localhost/flockmap:latest .
# docker/README.md says how to run it (compose.yaml).

FROM docker.io/library/debian:bookworm AS build
# The project's own install script, as on a bare machine; a layer of its own, so a change to
# the sources does not install again.
COPY scripts/deps.sh /src/scripts/deps.sh
RUN /src/scripts/deps.sh && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt /src/
COPY idl /src/idl
COPY common /src/common
COPY agent /src/agent
COPY leader /src/leader
COPY monitor /src/monitor
COPY sim /src/sim
COPY plot /src/plot
COPY app /src/app
COPY tools /src/tools
COPY ros2 /src/ros2
COPY scenarios /src/scenarios
COPY docker/runtime-packages.sh /src/docker/
# Without the tests: the image runs a swarm, the test suite runs on the host.
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DFLOCKMAP_WERROR=ON \
      -DFLOCKMAP_BUILD_TESTS=OFF >/dev/null && \
    cmake --build /build -j "$(nproc)" --target flockmap flockmap-agent flockmap-leader flockmap-monitor
# What goes into the runtime image: the binaries, and the Debian packages of every shared
# library they load (the runtime packages of what deps.sh installed, none of the -dev ones).
RUN mkdir -p /stage/bin && \
    cp /build/bin/flockmap /build/bin/flockmap-agent /build/bin/flockmap-leader \
       /build/bin/flockmap-monitor /usr/bin/fast-discovery-server /stage/bin/ && \
    /src/docker/runtime-packages.sh /stage/bin/* >/stage/runtime-packages && \
    cat /stage/runtime-packages

FROM docker.io/library/debian:bookworm AS runtime
COPY --from=build /stage/runtime-packages /tmp/runtime-packages
RUN apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      $(cat /tmp/runtime-packages) && \
    rm -rf /var/lib/apt/lists/* /tmp/runtime-packages
COPY --from=build /stage/bin/ /usr/local/bin/
COPY scenarios /usr/share/flockmap/scenarios
WORKDIR /work
# One process per container: the command names it (flockmap-agent --id 0 ..., flockmap sim ...).
CMD ["flockmap", "--help"]
