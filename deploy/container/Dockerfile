# pitsense images from Debian 12 packages alone (no registry needed). Two images:
#   pitsense      (target runtime)  the services, the simulator, launch; runtime libraries only
#   pitsense-pcd  (target pcd)      + PCL's PCD I/O (VTK) for pitsense-recorder, -eval, -report
# Both start FROM the base image that deploy/container/build.sh makes with mmdebstrap
# (minbase, the host's apt sources) and imports as localhost/pitsense-base:bookworm.
# A site that has a registry may replace that one line: build with --build-arg BASE=debian:12.
#
# The binaries come from one of two stages, chosen by --build-arg BINARIES=...:
#   compiled (default)  compiled here, in the `compile` stage (Release; ~15+ min on 2 cores)
#   prebuilt            taken from prebuilt/ in the build context: deploy/container/build.sh
#                       --prebuilt stages build/bin (a host build on the same Debian 12) there.
# Unused stages are skipped (podman/buildah --skip-unused-stages, the default; docker BuildKit).
#
#   deploy/container/build.sh                       # everything, compiled inside (sites)
#   deploy/container/build.sh --prebuilt            # from build/bin (CI, developers)
#   podman build -f deploy/container/Dockerfile --target runtime -t pitsense .
#   docker build -f deploy/container/Dockerfile --target pcd -t pitsense-pcd .
ARG BASE=localhost/pitsense-base:bookworm
ARG BINARIES=compiled

FROM ${BASE} AS compile
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY . .
# the executables only (no tests: they need the fixtures of ../shared and double the time)
RUN ./deploy/install-deps.sh \
 && cmake -G Ninja -S . -B /src/build-image -DCMAKE_BUILD_TYPE=Release -DPITSENSE_BUILD_TESTS=OFF \
 && cmake --build /src/build-image -j "$(nproc)" \
 && ./deploy/container/stage-binaries.sh /src/build-image/bin /out

FROM scratch AS compiled
COPY --from=compile /out/ /

FROM scratch AS prebuilt
COPY prebuilt/ /

FROM ${BINARIES} AS binaries

# The libraries first, the binaries last: a new build of the binaries redoes only the COPY layers.
FROM ${BASE} AS runtime-libs
ENV DEBIAN_FRONTEND=noninteractive
COPY deploy/container/packages-runtime.txt /usr/local/share/pitsense/
RUN apt-get update -qq \
 && grep -v '^#' /usr/local/share/pitsense/packages-runtime.txt \
    | xargs apt-get install -y -qq --no-install-recommends -o Dpkg::Options::=--force-unsafe-io >/dev/null \
 && { mountpoint -q /var/cache/apt/archives || apt-get clean; } && rm -rf /var/lib/apt/lists/* \
 && useradd --uid 10001 --user-group --home-dir /var/lib/pitsense --create-home \
      --shell /usr/sbin/nologin pitsense \
 && mkdir -p /etc/pitsense/config /etc/pitsense/dds /etc/pitsense/scenes /var/lib/pitsense/clouds \
 && chown pitsense:pitsense /var/lib/pitsense/clouds
# (build.sh mounts the host's apt cache at /var/cache/apt/archives: then it is left as it is)
# Configs and DDS XML are mounted (compose.yaml): /etc/pitsense/config/*.yaml,
# /etc/pitsense/dds/*.xml, scenes at /etc/pitsense/scenes; clouds go to /var/lib/pitsense/clouds.
ENV PITSENSE_DDS=cyclone
WORKDIR /var/lib/pitsense
ENTRYPOINT ["/usr/local/bin/pitsense"]

FROM runtime-libs AS pcd-libs
COPY deploy/container/packages-pcd.txt /usr/local/share/pitsense/
RUN apt-get update -qq \
 && grep -v '^#' /usr/local/share/pitsense/packages-pcd.txt \
    | xargs apt-get install -y -qq --no-install-recommends -o Dpkg::Options::=--force-unsafe-io >/dev/null \
 && { mountpoint -q /var/cache/apt/archives || apt-get clean; } && rm -rf /var/lib/apt/lists/*

FROM runtime-libs AS runtime
COPY --from=binaries /runtime/ /usr/local/bin/
USER 10001:10001

FROM pcd-libs AS pcd
COPY --from=binaries /runtime/ /usr/local/bin/
COPY --from=binaries /pcd/ /usr/local/bin/
USER 10001:10001
