# pitsense on Debian 12: the project's own install script, then a Release build.
# Build from the repository root:   docker build -f deploy/container/Dockerfile -t pitsense .
# One image serves every service; the compose file picks the command per container.
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /opt/pitsense
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN ./deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN CMAKE_BUILD_TYPE=Release PITSENSE_BUILD_DIR=/opt/pitsense/build ./deploy/build.sh \
 && install -m 0755 build/bin/pitsense* /usr/local/bin/
# Large clouds: raise the socket buffer limits on the host (see docs/deployment.md);
# containers share the host's net.core.rmem_max.
ENV PITSENSE_DDS=cyclone
ENTRYPOINT ["pitsense"]
