# Two graspd replicas behind nginx, and the end-to-end suite through nginx:
#   docker compose -f docker/compose.yaml up --build --exit-code-from integration
# Just the service on localhost:8080:
#   docker compose -f docker/compose.yaml up --build graspd-a graspd-b nginx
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
  stop_grace_period: 65s   # --max-deadline-ms (60 s) + 1 s drain, and some margin
  restart: unless-stopped
  healthcheck:
    test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:8080/readyz"]
    interval: 5s
    timeout: 3s
    start_period: 20s
    retries: 3

services:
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
