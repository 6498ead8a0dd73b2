#pragma once
/// The test harness shared by the tests that talk to a real graspd over HTTP: LiveServer (the
/// graspd program as a child process, graspd_process.h, and its endpoints through cpp-httplib),
/// eventually() (a bounded wait for a condition another thread or process makes true) and
/// base64_encode (image bodies in JSON). Keep cpp-httplib out of translation units that include
/// Eigen (its <resolv.h> defines _res).

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "graspd_process.h"

namespace grasp::testing {

/// graspd (GRASPD_PATH) with the given flags on 127.0.0.1:<free port>.
class LiveServer {
 public:
  explicit LiveServer(std::vector<std::string> flags) : process_(std::move(flags)) {}

  int port() const { return process_.port(); }
  /// Waits (bounded) for graspd's "graspd ready" line.
  bool wait_ready(std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    return process_.wait_ready(timeout);
  }

  /// POST path with a JSON body: the status (0 when no answer) and the JSON body (discarded
  /// when it is not JSON).
  std::pair<int, nlohmann::json> post(const std::string& path, const nlohmann::json& body) const {
    httplib::Client client("127.0.0.1", port());
    client.set_read_timeout(60, 0);
    auto r = client.Post(path, body.dump(), "application/json");
    if (!r) return {0, nullptr};
    return {r->status, nlohmann::json::parse(r->body, nullptr, false)};
  }
  /// GET path: the status (0 when no answer) and the body.
  std::pair<int, std::string> get(const std::string& path) const {
    httplib::Client client("127.0.0.1", port());
    auto r = client.Get(path);
    return r ? std::pair<int, std::string>{r->status, r->body} : std::pair<int, std::string>{0, {}};
  }

  /// POST /v1/grasps; a test failure (and {}) unless 200.
  nlohmann::json plan(const nlohmann::json& request) const {
    auto [status, body] = post("/v1/grasps", request);
    if (status != 200) {
      ADD_FAILURE() << "POST /v1/grasps: " << status << " " << body.dump();
      return nlohmann::json::object();
    }
    return body;
  }
  nlohmann::json readyz() const {
    return nlohmann::json::parse(get("/readyz").second, nullptr, false);
  }
  std::string metrics() const { return get("/metrics").second; }

 private:
  GraspdProcess process_;
};

/// Waits (bounded) until pred holds, checking every `every`: for a state another thread or
/// process reaches, which gives no event to wait on.
template <typename Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = std::chrono::seconds(10),
                std::chrono::milliseconds every = std::chrono::milliseconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(every);  // checking interval of a bounded wait
  }
  return pred();
}

/// RFC 4648 base64 with padding.
inline std::string base64_encode(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto at = [&](std::size_t k) {
    return k < bytes.size() ? static_cast<unsigned>(static_cast<unsigned char>(bytes[k])) : 0u;
  };
  std::string out;
  for (std::size_t k = 0; k < bytes.size(); k += 3) {
    const unsigned v = (at(k) << 16) | (at(k + 1) << 8) | at(k + 2);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += k + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += k + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

}  // namespace grasp::testing
