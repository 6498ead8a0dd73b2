// Fuzz target: multipart/form-data bodies of POST /v1/grasps, through the real parser.
//
// graspd takes multipart bodies from cpp-httplib's own parser (httplib::detail::
// MultipartFormDataParser, run by httplib::Server while it reads the body) and then
// Server::Impl::read_multipart (the "image" and "options" parts). Both are reached only from a
// live request, so this target starts the real grasp::server::Server in-process on an ephemeral
// loopback port (real image decoder, small limits) and sends each input over one keep-alive
// connection: the first line of the input is the Content-Type header value (so the boundary
// parameter is fuzzed too), the rest is the body. A sanitizer report on any server thread ends
// the process and libFuzzer saves the input.
//
// Checks: no 500 (503 is allowed: a sweep past its deadline), and every error answer is a
// problem JSON naming its own status.

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "fuzz_check.h"
#include "grasp/server/server.h"
#include "grasp/vision/image.h"

namespace {

using grasp::fuzz::fail;

struct Live {
  std::unique_ptr<grasp::server::Server> server;
  std::thread thread;
  std::unique_ptr<httplib::Client> client;
};

Live* start() {
  spdlog::set_level(spdlog::level::off);  // no access log line per input
  grasp::server::Config config;
  config.port = 0;
  config.workers = 1;
  config.queue_depth = 2;
  config.http_threads = 4;
  config.cache_entries = 64;
  config.max_body_bytes = 1 << 16;
  config.deadline_ms = 300;  // a valid image may start a sweep: keep each input short
  config.max_deadline_ms = 300;
  config.max_image_pixels = 1 << 16;
  config = config.resolved();
  auto* live = new Live;  // lives until the process exits
  live->server = std::make_unique<grasp::server::Server>(
      config, grasp::server::Hooks{grasp::vision::image_decoder(
                  config.max_image_pixels, grasp::api::RequestLimits{}.max_obstacles + 1)});
  const int port = live->server->bind();
  if (port <= 0) fail("cannot bind a loopback port");
  live->thread = std::thread([live] { live->server->listen(); });
  live->thread.detach();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!live->server->ready()) {
    if (std::chrono::steady_clock::now() > give_up) fail("graspd did not get ready in 120 s");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  live->client = std::make_unique<httplib::Client>("127.0.0.1", port);
  live->client->set_keep_alive(true);
  live->client->set_read_timeout(20, 0);
  live->client->set_write_timeout(20, 0);
  return live;
}

void check_answer(const httplib::Response& res) {
  if (res.status == 500 || res.status > 503) {
    fail("POST /v1/grasps answered " + std::to_string(res.status) + ": " + res.body);
  }
  if (res.status < 400 || res.body.empty()) return;
  const auto problem = nlohmann::json::parse(res.body, nullptr, false);
  if (problem.is_discarded() || !problem.is_object() || problem.value("status", 0) != res.status) {
    fail("error answer " + std::to_string(res.status) + " is not its problem JSON: " + res.body);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Live* live = start();
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = input.find('\n');
  std::string content_type = input.substr(0, eol);
  const std::string body = eol == std::string::npos ? std::string() : input.substr(eol + 1);
  std::erase_if(content_type, [](char c) { return c == '\r' || c == '\0'; });
  if (content_type.empty()) content_type = "multipart/form-data";
  const auto res = live->client->Post("/v1/grasps", body, content_type.c_str());
  if (res) check_answer(*res);
  return 0;
}
