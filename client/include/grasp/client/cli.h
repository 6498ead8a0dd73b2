#pragma once
/// graspctl's logic, testable without a process: run_cli(argv) with injected streams.

#include <iosfwd>
#include <string>
#include <vector>

namespace grasp::client {

/// graspctl exit codes (also in `graspctl --help`).
enum ExitCode : int {
  kExitOk = 0,              ///< done; includes a plan whose best grasp is infeasible
  kExitPlanningFailed = 1,  ///< valid request, but planning could not finish (cancelled, internal)
  kExitUsage = 2,           ///< bad command line, or remote mode (not available yet)
  kExitInvalidRequest = 3,  ///< the request is invalid: problem details JSON on stderr
  kExitIo = 4,              ///< a file could not be read or the output written
};

/// argv[0] is the program name. `in` serves "-" (stdin).
int run_cli(int argc, const char* const* argv, std::istream& in, std::ostream& out, std::ostream& err);
int run_cli(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace grasp::client
