# rollout: build, test and run the service on Debian 12 (bookworm).
#   docker build -t rollout .
#   docker run --rm -p 8080:8080 -v rollout-data:/data rollout
# The image builds with -Werror, runs the C++ test suite (the build fails if a test fails), then
# runs rollout-server on 0.0.0.0:8080 as the unprivileged user `rollout`, with the SQLite
# database on the volume /data.
FROM debian:12

ARG DEBIAN_FRONTEND=noninteractive
# The same apt package list as scripts/setup.sh (keep the two in step). Node.js and npm come
# from Debian here: the base image has neither.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      build-essential cmake pkg-config git ca-certificates \
      libeigen3-dev libboost1.81-dev nlohmann-json3-dev \
      libsqlite3-dev libsqlitecpp-dev sqlite3 zlib1g-dev \
      catch2 libspdlog-dev libcli11-dev libbenchmark-dev \
      chromium curl python3 python3-websockets \
      nodejs npm \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . /src
RUN rm -rf build web/node_modules tests/e2e/node_modules tests/interop/node_modules
# The viewer's libraries (uPlot, three.js) are served from web/node_modules: without them the page
# at / cannot load its modules.
RUN cd web && npm ci --no-audit --no-fund --loglevel=error
# The interop tests read the MCAP and Arrow exports with the ecosystem's npm readers.
RUN cd tests/interop && npm ci --no-audit --no-fund --loglevel=error

# Build (warnings are errors), then the C++ suite. The viewer's headless-browser tests need
# network access for npm; they run in CI (scripts/test.sh), not here.
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROLLOUT_WERROR=ON -DROLLOUT_E2E=OFF \
 && cmake --build build -j "$(nproc)" \
 && ctest --test-dir build -j "$(nproc)" --output-on-failure -E "^e2e"

RUN useradd --system --create-home --home-dir /home/rollout --shell /usr/sbin/nologin rollout \
 && mkdir -p /data \
 && chown rollout:rollout /data
VOLUME ["/data"]
USER rollout
EXPOSE 8080
ENV ROLLOUT_HOST=0.0.0.0 \
    ROLLOUT_PORT=8080 \
    ROLLOUT_DB=/data/rollout.db \
    ROLLOUT_WEB=/src/web \
    ROLLOUT_OPENAPI=/src/api/openapi.json
HEALTHCHECK --interval=30s --timeout=3s CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080"]
ENTRYPOINT ["/src/build/server/rollout-server"]
