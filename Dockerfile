# rollout: the service on Debian 12 (bookworm), in two stages.
#   docker build -t rollout .          (or: scripts/image-check.sh, which builds it with Buildah)
#   docker run --rm -p 8080:8080 -v rollout-data:/data rollout
# Stage `build` has the compilers and -dev packages and builds only what the image ships: the
# server, the CLI and the viewer's npm libraries. Stage `runtime` (the image) holds those, the web
# root, the API document and the Debian runtime packages of the shared libraries the two programs
# link, and runs rollout-server on 0.0.0.0:8080 as the unprivileged user `rollout`, with the
# SQLite database on the volume /data. The C++ tests run in CI (scripts/test.sh), and
# scripts/image-check.sh runs the README tour against the server inside the built image.

FROM debian:12 AS build
ARG DEBIAN_FRONTEND=noninteractive
# A CA bundle for npm, for registries reached through a TLS-inspecting proxy (a path mounted into
# the build, e.g. buildah bud -v /etc/ssl/certs/ca-certificates.crt:/run/build-ca.crt:ro
# --build-arg npm_config_cafile=/run/build-ca.crt). npm reads it from the environment; unset, npm
# uses its own CA list.
ARG npm_config_cafile
# What building the server and the CLI needs: the build part of scripts/setup.sh's list
# (tests/packaging/docker_packages.sh checks the two against each other). Node.js and npm come from
# Debian here: the base image has neither.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      build-essential cmake pkg-config ca-certificates \
      libeigen3-dev libboost1.81-dev nlohmann-json3-dev \
      libsqlite3-dev libsqlitecpp-dev zlib1g-dev \
      libspdlog-dev libcli11-dev libpqxx-dev \
      nodejs npm \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
# The viewer's libraries (uPlot, three.js) are served from web/node_modules: without them the page
# at / cannot load its modules. Only the package files first, so this layer survives code changes.
COPY web/package.json web/package-lock.json /src/web/
RUN cd web && npm ci --omit=dev --no-audit --no-fund --loglevel=error

COPY CMakeLists.txt /src/
COPY cmake /src/cmake
COPY core /src/core
COPY api /src/api
COPY server /src/server
COPY web /src/web-src
# Warnings are errors and a unity build, as in CI. Tests and benchmarks are not configured (they
# run in CI).
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROLLOUT_WERROR=ON -DCMAKE_UNITY_BUILD=ON \
          -DROLLOUT_BUILD_TESTS=OFF -DROLLOUT_BUILD_BENCH=OFF \
 && cmake --build build -j "$(nproc)" --target rollout-server rollout \
 && strip build/server/rollout-server build/server/rollout \
 && mkdir -p /out/bin /out/share \
 && cp build/server/rollout-server build/server/rollout /out/bin/ \
 && cp -r web-src /out/share/web && rm -rf /out/share/web/node_modules \
 && cp -r web/node_modules /out/share/web/node_modules \
 && cp api/openapi.json /out/share/openapi.json \
 && cp api/figures.json /out/share/figures.json

FROM debian:12 AS runtime
ARG DEBIAN_FRONTEND=noninteractive
# The runtime packages of the shared libraries rollout-server and rollout link (SQLiteCpp, Eigen,
# Boost, nlohmann-json and CLI11 are static or header-only; libstdc++ and libc are in the base).
# libfmt9 is linked directly, not only through spdlog; zlib1g (in the base too) is linked by the
# api library for the MCAP/Arrow checksums. libpqxx-6.4 (the PostgreSQL store) links libpq5, which
# brings TLS (libssl3, GnuTLS through LDAP) and Kerberos: every package of those libraries is
# listed, so the check below sees each one installed.
# tests/packaging/docker_packages.sh checks this list against the built binaries' ldd.
# The user's uid and gid are fixed (999): Kubernetes can only verify runAsNonRoot for a numeric
# user, so deploy/k8s names it (tests/deploy checks the two agree).
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      libsqlite3-0 libspdlog1.10 libfmt9 zlib1g \
      libpqxx-6.4 libpq5 libssl3 libgssapi-krb5-2 libkrb5-3 libk5crypto3 libkrb5support0 \
      libcom-err2 libkeyutils1 libldap-2.5-0 libsasl2-2 libgnutls30 libp11-kit0 libidn2-0 \
      libunistring2 libtasn1-6 libnettle8 libhogweed6 libgmp10 libffi8 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log \
 && groupadd --system --gid 999 rollout \
 && useradd --system --uid 999 --gid rollout --create-home --home-dir /home/rollout \
      --shell /usr/sbin/nologin rollout \
 && mkdir -p /data \
 && chown rollout:rollout /data

COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/share/ /usr/local/share/rollout/

VOLUME ["/data"]
USER rollout
WORKDIR /home/rollout
EXPOSE 8080
ENV ROLLOUT_HOST=0.0.0.0 \
    ROLLOUT_PORT=8080 \
    ROLLOUT_DB=/data/rollout.db \
    ROLLOUT_WEB=/usr/local/share/rollout/web \
    ROLLOUT_OPENAPI=/usr/local/share/rollout/openapi.json \
    ROLLOUT_FIGURES=/usr/local/share/rollout/figures.json
HEALTHCHECK --interval=30s --timeout=3s CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080"]
ENTRYPOINT ["/usr/local/bin/rollout-server"]
