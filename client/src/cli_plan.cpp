// graspctl plan, evaluate and quality: one request file (or picture), its answer printed.
#include <istream>
#include <ostream>

#include "cli_commands.h"
#include "cli_io.h"
#include "cli_outcome.h"
#include "grasp/client/format.h"

namespace grasp::client::cli {

int run_request(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  const bool image = !o.image.empty();
  if (!image && !o.image_options.empty()) {
    return usage_error(err,
                       "--pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px, "
                       "--objects and --order go "
                       "with "
                       "--image",
                       o.command);
  }
  if (image && o.positional.size() > 1)
    return usage_error(err, "with --image, give at most one request file", o.command);
  if (!image && o.positional.size() != 1) {
    return usage_error(err,
                       o.positional.empty() ? "missing the request file (or - for stdin)"
                                            : "expected one request file, got " +
                                                  std::to_string(o.positional.size()),
                       o.command);
  }
  const Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return report(r, err);
  if (o.json) {
    print_json(r.body, out);
  } else if (o.command == "evaluate") {
    print_evaluate_text(r.body, out);
  } else if (o.command == "quality") {
    print_quality_text(r.body, out);
  } else if (r.body.contains("objects")) {
    print_scene_text(r.body, out);
  } else {
    if (image && r.body.contains("image")) print_image_text(r.body, out);
    print_plan_text(r.body, out);
  }
  return write_output(out, err);
}

}  // namespace grasp::client::cli
