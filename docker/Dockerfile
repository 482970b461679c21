# drcmpc container image: docker/README.md. Build from the repository root:
#   podman build --format docker --network host -f docker/Dockerfile -t drcmpc .
# Stages: `build` (compile the three programs), `test` (compile and run the unit tests; only
# with --target test), `runtime` (the default: a slim image with the programs, the dashboard
# and the configuration, on `runtime-base`: its packages, user and entry point) and
# `runtime-prebuilt` (the same image with programs a Debian 12 host already compiled from these
# sources: --target runtime-prebuilt --build-context prebuilt-bin=build/bin; the test command
# does so, to compile once, not twice). Every stage installs its Debian packages from
# scripts/packages.txt, the same list as the README's commands, through the same script.
ARG BASE_IMAGE=docker.io/library/debian:bookworm

FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The package list alone first, so that the package layer is reused when only sources change.
COPY scripts/packages.txt scripts/install-deps.sh scripts/
RUN bash scripts/install-deps.sh build && rm -rf /var/lib/apt/lists/*
COPY . .
# The plotting library the dashboard serves: from npm (package-lock.json, production packages
# only), unless the context already has it (dashboard/vendor/, made from the same lock file by
# scripts/dashboard-deps.sh, as in the README's commands and scripts/container-test.sh).
# HOST_CA: a CA bundle mounted into the build (podman build -v) for machines whose HTTPS goes
# through an intercepting proxy, as on the project's machines.
ARG HOST_CA=""
RUN if [ ! -f dashboard/vendor/plotly-cartesian.min.js ]; then \
      bash scripts/install-deps.sh dashboard && rm -rf /var/lib/apt/lists/* \
      && if [ -n "${HOST_CA}" ]; then export NODE_EXTRA_CA_CERTS="${HOST_CA}"; fi \
      && npm ci --omit=dev --no-audit --no-fund --loglevel=error \
      && mkdir -p dashboard/vendor \
      && cp node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js dashboard/vendor/ \
      && rm -rf node_modules; \
    fi
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDRCMPC_BUILD_TESTS=OFF \
      -DDRCMPC_BUILD_BENCH=OFF \
 && cmake --build build -j"$(nproc)" --target drcmpc drcmpc-service drcmpc-client

FROM build AS test
RUN bash scripts/install-deps.sh test && rm -rf /var/lib/apt/lists/*
# The HTTP API's contract tests run on node with the development packages (ajv, swagger-parser).
ARG HOST_CA=""
RUN bash scripts/install-deps.sh dashboard && rm -rf /var/lib/apt/lists/* \
 && if [ -n "${HOST_CA}" ]; then export NODE_EXTRA_CA_CERTS="${HOST_CA}"; fi \
 && npm ci --no-audit --no-fund --loglevel=error
RUN cmake -S . -B build -DDRCMPC_BUILD_TESTS=ON \
 && cmake --build build -j"$(nproc)" \
 && ctest --test-dir build --output-on-failure --no-tests=error -j"$(nproc)" \
      --exclude-regex '^(browser|container)\.|^study\.slurm$'

FROM ${BASE_IMAGE} AS runtime-base
ENV DEBIAN_FRONTEND=noninteractive
COPY scripts/packages.txt scripts/install-deps.sh /tmp/drcmpc-deps/
RUN bash /tmp/drcmpc-deps/install-deps.sh runtime \
 && rm -rf /var/lib/apt/lists/* /tmp/drcmpc-deps \
 && useradd --system --home-dir /var/lib/drcmpc --shell /usr/sbin/nologin drcmpc \
 && mkdir -p /var/lib/drcmpc/models /var/lib/drcmpc/logs \
 && chown -R drcmpc:drcmpc /var/lib/drcmpc
USER drcmpc
WORKDIR /var/lib/drcmpc
VOLUME ["/var/lib/drcmpc/models", "/var/lib/drcmpc/logs"]
EXPOSE 8080
# The health check's port: set DRCMPC_HTTP_PORT too when a mounted configuration changes it.
ENV DRCMPC_HTTP_PORT=8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${DRCMPC_HTTP_PORT}/v1/health" || exit 1
ENTRYPOINT ["drcmpc-service"]
CMD ["--config", "/etc/drcmpc/service.json"]

# The host's programs (the build context prebuilt-bin), with the context's dashboard (whose
# dashboard/vendor/ scripts/dashboard-deps.sh made) and configuration.
FROM runtime-base AS runtime-prebuilt
COPY --from=prebuilt-bin drcmpc drcmpc-service drcmpc-client /usr/local/bin/
COPY dashboard /usr/share/drcmpc/dashboard
COPY config /etc/drcmpc
COPY docker/service.json /etc/drcmpc/service.json

# The default target: the programs compiled by the build stage.
FROM runtime-base AS runtime
COPY --from=build /src/build/bin/drcmpc /src/build/bin/drcmpc-service /src/build/bin/drcmpc-client \
     /usr/local/bin/
COPY --from=build /src/dashboard /usr/share/drcmpc/dashboard
COPY --from=build /src/config /etc/drcmpc
COPY docker/service.json /etc/drcmpc/service.json
