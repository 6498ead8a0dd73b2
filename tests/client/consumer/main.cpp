// Links grasp::client from the installed package: a Client call with no server behind it must
// fail as "no answer" (status 0), and a problem+json body must read back through grasp::problem.
#include <iostream>

#include "grasp/api/problem.h"
#include "grasp/client/client.h"

int main() {
  grasp::ClientOptions o;
  o.base_url = "http://127.0.0.1:1";
  o.retry.max_attempts = 1;
  const auto r = grasp::Client(o).livez();
  if (r || r.error().status() != 0) return 1;
  const auto p = grasp::api::problem_from_json(
      nlohmann::json{{"type", "/problems/cancelled"}, {"detail", "retry"}}, 503);
  if (p.status != 503 || p.title.empty()) return 2;
  std::cout << "client linked\n";
  return 0;
}
