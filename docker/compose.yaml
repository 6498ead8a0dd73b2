# Two graspd replicas sharing results through redis, behind nginx, and the end-to-end suite
# through nginx:
#   docker compose -f docker/compose.yaml up --build --exit-code-from integration
# Just the service on localhost:8080:
#   docker compose -f docker/compose.yaml up --build redis graspd-a graspd-b nginx
# tests/integration/topology_test.py runs the same topology on loopback without a Docker engine.
name: graspd

x-graspd: &graspd
  build:
    context: ..
    dockerfile: docker/Dockerfile
    target: runtime
  environment:
    GRASPD_WORKERS: "2"
    GRASPD_LOG_FORMAT: json
    # The shared second cache level; graspd serves without it while it is down (docs/operations.md).
    GRASPD_REDIS: redis://redis:6379/0
  depends_on:
    redis: {condition: service_started}
  stop_grace_period: 65s   # --max-deadline-ms (60 s) + 1 s drain, and some margin
  restart: unless-stopped
  healthcheck:
    test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/readyz"]
    interval: 5s
    timeout: 3s
    start_period: 20s
    retries: 3

services:
  redis:
    image: redis:7.0   # the version Debian 12 ships
    # A cache, not a store: no persistence; evicts least recently used keys past 256 MB.
    command: ["redis-server", "--save", "", "--appendonly", "no", "--maxmemory", "256mb",
              "--maxmemory-policy", "allkeys-lru"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 3
    restart: unless-stopped

  graspd-a: *graspd
  graspd-b: *graspd   # same build: the second one comes from the layer cache

  nginx:
    image: nginx:1.22
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    ports:
      - "8080:8080"
    depends_on:
      graspd-a: {condition: service_healthy}
      graspd-b: {condition: service_healthy}

  integration:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: build
    image: graspd-build:local
    working_dir: /src
    environment:
      GRASPD_URL: http://nginx:8080
    command:
      - python3
      - tests/integration/e2e_test.py
      - --graspctl
      - build/release/client/graspctl
      - --examples
      - examples
      - --openapi
      - server/openapi.json
    depends_on:
      nginx: {condition: service_started}
    restart: "no"
