# The image deploy/k8s/*.yaml run: ERCS's three binaries on Debian 12.
# From the source root:  docker build -f deploy/k8s/Dockerfile -t ercs:0.1.0 .
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN rm -rf build && deploy/install-deps.sh --build-only && \
    deploy/build.sh -DERCS_BUILD_TESTS=OFF -DERCS_BUILD_BENCHMARKS=OFF

FROM debian:12-slim
RUN apt-get update -qq && \
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libbullet3.24 libfmt9 libprotobuf32 libspdlog1.10 libsqlite3-0 libtomlplusplus3 libzmq5 sqlite3 && \
    rm -rf /var/lib/apt/lists/* && \
    useradd --system --uid 10001 --user-group --home-dir /var/lib/ercs --no-create-home ercs
COPY --from=build /src/build/bin/ercs-master /src/build/bin/ercs-worker /src/build/bin/ercs-query /usr/local/bin/
USER 10001
