# graspd in a container: docker build -f docker/Dockerfile -t graspd .   (context: the repository)
# Two stages on Debian 12: `build` has the -dev packages (scripts/install-deps) and the release
# build, and is also the image of compose's `integration` service (graspctl, python3, examples);
# the final stage has graspd and only the runtime libraries it links.

FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# install-deps alone first, so the package layer is cached across source changes. tests/ui is
# not copied: install-deps skips its npm step without tests/ui/package-lock.json.
COPY scripts/install-deps scripts/install-deps
RUN scripts/install-deps && rm -rf /var/lib/apt/lists/*
COPY CMakeLists.txt CMakePresets.json ./
COPY cmake cmake
COPY core core
COPY api api
COPY client client
COPY server server
COPY tests tests
COPY bench bench
COPY examples examples
RUN cmake --preset release -DGRASP_BUILD_TESTS=OFF -DGRASP_BUILD_BENCH=OFF \
 && cmake --build --preset release -j "$(nproc)" --target graspd graspctl

FROM debian:12-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
# The libraries graspd itself links (readelf -d: NEEDED), by Debian package (dpkg -S); their own
# dependencies come with them. curl: the HEALTHCHECK.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      libopencv-core406 libopencv-imgproc406 libopencv-imgcodecs406 \
      libcpp-httplib0.11 libspdlog1.10 libfmt9 libhiredis0.14 \
      curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin graspd
COPY --from=build /src/build/release/server/graspd /usr/local/bin/graspd
USER 10001:10001
# All interfaces inside the container (graspd's own default is 127.0.0.1). Every flag has a
# GRASPD_* variable: `docker run -e GRASPD_WORKERS=4 ...` (graspd --help).
ENV GRASPD_HOST=0.0.0.0 GRASPD_PORT=8080
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s --retries=3 \
  CMD curl -fsS -o /dev/null http://127.0.0.1:8080/livez || exit 1
# SIGTERM drains (readyz 503, admitted sweeps finish, exit 0): give it --max-deadline-ms + 1 s.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/graspd"]
