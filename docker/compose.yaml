# drcmpc-service as a compose project (docker/README.md). From the repository root:
#   podman-compose -f docker/compose.yaml up      (or: docker compose -f docker/compose.yaml up)
# The service listens on 127.0.0.1 and Fast DDS runs over loopback only, so the container shares
# the host's network namespace: never a bridge network (podman's default bridge rewrites the
# host's iptables), and nothing listens beyond 127.0.0.1.
name: drcmpc
services:
  service:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: runtime
      network: host
    image: localhost/drcmpc:latest
    network_mode: host
    ulimits:
      nofile: {soft: 1024, hard: 1024}
      nproc: {soft: 4096, hard: 4096}
    volumes:
      - models:/var/lib/drcmpc/models
      - logs:/var/lib/drcmpc/logs
    stop_signal: SIGTERM
    stop_grace_period: 30s
    healthcheck:
      test: ["CMD", "curl", "-fsS", "http://127.0.0.1:8080/v1/health"]
      interval: 10s
      timeout: 3s
      start_period: 30s
      retries: 3
    restart: unless-stopped
volumes:
  models: {}
  logs: {}
