#pragma once
/// graspctl's logic, testable without a process: run_cli(argv) with injected streams.

#include <iosfwd>
#include <string>
#include <vector>

namespace grasp::client {

/// graspctl exit codes (also in `graspctl --help`).
enum ExitCode : int {
  kExitOk = 0,              ///< done; includes a plan whose best grasp is infeasible
  kExitPlanningFailed = 1,  ///< valid request, but planning could not finish (cancelled, 5xx,
                            ///< internal); health: alive but not ready
  kExitUsage = 2,           ///< bad command line; neither --server, GRASPD_URL nor --local
  kExitInvalidRequest = 3,  ///< the request is invalid (any 4xx): problem details JSON on stderr
  kExitIo = 4,              ///< a file could not be read or the output written
  kExitUnavailable = 5,     ///< no answer from graspd (refused, timeout, bad URL)
  kExitBatchFailed = 6,     ///< batch: at least one file failed
};

/// argv[0] is the program name. `in` serves "-" (stdin).
int run_cli(int argc, const char* const* argv, std::istream& in, std::ostream& out,
            std::ostream& err);
int run_cli(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
            std::ostream& err);

}  // namespace grasp::client
