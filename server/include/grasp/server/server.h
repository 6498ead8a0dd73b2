#pragma once
/// graspd's HTTP service: routes (cpp-httplib), the sweep worker pool with admission control,
/// the results cache, metrics, the access log and the hardening that Debian's cpp-httplib 0.11.4
/// leaves to the application. docs/api.md describes every endpoint; server/openapi.json is the
/// contract, served at GET /openapi.json.
///
/// Lifecycle: bind() -> listen() (blocks; readiness 200 once a warm-up plan has run) ->, from
/// another thread, begin_drain() (readiness 503, new sweeps 503) -> wait_sweeps_idle() ->
/// stop() (stops accepting, in-flight requests finish) -> listen() returns.

#include <chrono>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "grasp/api/plan_input.h"
#include "grasp/api/problem.h"
#include "grasp/core/geometry.h"
#include "grasp/server/config.h"

namespace grasp::server {

/// An image to turn into the object's outline, what a decoder found, and the decoder: the api's
/// types (grasp/api/plan_input.h). A decoder runs on an HTTP thread and may be called
/// concurrently; the plan itself then goes through the cache like a polygon's.
using ImageInput = api::ImageInput;
using DecodedImage = api::DecodedImage;
using ImageDecoder = api::ImageDecoder;

/// Extension points, empty by default.
struct Hooks {
  /// Turns every image input (JSON {"image": ...}, a raw image body, a multipart "image" part)
  /// into the object's outline. Empty: the Server installs graspd's own, vision::image_decoder
  /// (Config::max_image_pixels); tests plug in a decoder of their own.
  ImageDecoder image_decoder;
  /// Called once, on a worker, when the warm-up plan has run and /readyz first answers 200
  /// (graspd prints "graspd ready" on stdout here). Empty: nothing.
  std::function<void()> on_ready;
};

class Server {
 public:
  explicit Server(const Config& config, Hooks hooks = {});
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds config.host:config.port (0: a free port). Returns the port, or -1.
  int bind();
  /// Serves until stop(). Call after bind(). Returns true when it stopped cleanly.
  bool listen();
  /// From another thread: readiness 503 and new sweeps 503; in-flight requests go on.
  void begin_drain();
  /// Waits until no sweep is admitted, at most timeout; true when none is.
  bool wait_sweeps_idle(std::chrono::milliseconds timeout);
  /// Cancels every sweep at its next approach angle (their requests answer 503).
  void cancel_sweeps();
  /// Stops accepting and makes listen() return once in-flight requests are answered.
  void stop();
  /// True once the warm-up has run and the server is not draining.
  bool ready() const;

  const Config& config() const;  ///< resolved

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The whole graspd program: flags and environment, logging, signals (SIGTERM/SIGINT drain and
/// exit 0), serve. main() is run_graspd(argc, argv, {}); tests may pass hooks.
int run_graspd(int argc, char** argv, const Hooks& hooks);

}  // namespace grasp::server
