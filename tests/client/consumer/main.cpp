// Links grasp::client from the installed package: a Client call (no server: status 0) and a
// local plan through graspctl's logic, so core and api are linked too.
#include <iostream>
#include <sstream>

#include "grasp/client/cli.h"
#include "grasp/client/client.h"

int main() {
  grasp::ClientOptions o;
  o.base_url = "http://127.0.0.1:1";
  o.retry.max_attempts = 1;
  const auto r = grasp::Client(o).livez();
  if (r || r.error().status() != 0) return 1;
  std::istringstream in(R"({"object": {"polygon": [[0, 0], [70, 0], [70, 50], [0, 50]]},
                            "search": {"step_deg": 30}})");
  std::ostringstream out, err;
  const int code =
      grasp::client::run_cli({"graspctl", "plan", "--local", "--json", "-"}, in, out, err);
  std::cout << (code == 0 ? "planned" : err.str()) << "\n";
  return code;
}
