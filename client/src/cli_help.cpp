// graspctl's help texts: the overview and one page per command (what each option means).
#include "cli_help.h"

namespace grasp::client::cli {
namespace {

constexpr std::string_view kTopHelp =
    R"(graspctl - grasp planner for a two-fingered robot hand (Shaaban & Mohamed 2012)

Usage:
  graspctl <command> [--server URL | --local] [options]
  graspctl <command> --help
  graspctl help [<command>]

Commands:
  plan       plan a grasp for an object contour        REQUEST.json  -> RESULT
  evaluate   score given hand poses, without moving    EVALUATE.json -> {"grasps": [...]}
  hand       print the default hand and every default constant and limit
  render     plan and draw the grasp: SVG, PNG, Q curve, sheet of alternatives, force space
  batch      plan many request files (or a folder) in parallel: JSON Lines + a summary table
  health     ask a graspd whether it is alive and ready (remote only)
  quality    form closure and Ferrari-Canny epsilon of contacts  QUALITY.json -> metrics (local by default)

Options:
  --server URL      the graspd to ask (default: $GRASPD_URL); e.g. http://127.0.0.1:8080
  --local           run the planner in this process instead (no server)
  --timeout-ms N    read/write timeout of each HTTP request (default 65000)
  --retries N       attempts in all on 503/429 answers, honouring Retry-After (default 4)
  -h, --help        help (also after a command)
  --version         print the version

Requests are JSON; lengths in mm (the object polygon may use "units": "cm", "m", "in"),
angles in degrees from +x toward +y. Unknown request fields are rejected, not ignored.
Example requests: examples/requests/*.json.

Remote mode (without --local) sends the request to graspd (docs/api.md) and prints its
answer exactly as --local would; it uses
  GRASPD_URL        base URL of the graspd service when --server is not given
  GRASPD_API_TOKEN  bearer token sent to it (Authorization: Bearer ...)

Exit codes:
  0  success; this includes a plan whose best grasp is not feasible (best.feasible false)
  1  the request was valid but planning could not finish (cancelled, internal error),
     or graspd answered 5xx (503 overloaded/cancelled after the retries, 500); `health`: not ready
  2  usage error: unknown command or option, missing or extra argument, neither --server,
     GRASPD_URL nor --local
  3  invalid request: the problem details (RFC 9457 JSON) go to stderr, exactly as the
     graspd service answers them (any 4xx, including 401 without the right token, 404)
  4  I/O error: the request file is missing or unreadable, or the output cannot be written
  5  no answer from graspd: connection refused, timeout, bad URL
  6  batch: at least one file failed (each failure is a JSON line with its problem)
)";

constexpr std::string_view kPlanHelp =
    R"(Usage: graspctl plan [--server URL | --local] [--json] [--threads N] REQUEST.json|-
       graspctl plan [--server URL | --local] [--json] --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json]

Plans a grasp (Algorithm 2 over the approach angles of "search") and prints the best grasp,
its alternatives and timing; with --json the full RESULT JSON (2-space indent).

  REQUEST.json   the request file; - reads stdin
  --server URL   ask this graspd (default $GRASPD_URL); the RESULT adds "cache" and "request_id"
  --local        plan in this process
  --json         print the RESULT JSON instead of the table
  --threads N    worker threads with --local (default: hardware concurrency); results do not
                 depend on N
  --timeout-ms N, --retries N: as in `graspctl --help`

Image input (PNG, JPEG, BMP, TIFF, PBM/PGM/PPM; the object is the largest outline, holes ignored):
  --image FILE          plan the object in this picture; REQUEST.json, if given, supplies the other
                        fields (search, hand, ...) and must not hold "object" or "units"
  --pixels-per-mm X     the picture's scale, or
  --fit-mm X            scale so the object's longer side (of its minimum rectangle) is X mm, or
  --homography H        a calibrated camera: nine numbers, row by row, comma-separated, the
                        homography from pixels to the work plane's mm (findHomography's), or
  --camera JSON         the image option "camera" as JSON: {"homography": [[...], [...], [...]]}
                        or {"pixels_per_mm": X, "origin_px": [x, y], "rotation_deg": A}
  --polarity P          auto (default: the background covers most of the border), dark_on_light,
                        light_on_dark
  --threshold N         gray level 0-254 (light means gray > N); default Otsu's
  --min-speck-px N      drop object specks smaller than N pixels (default 64)
  --objects all         plan every part of the picture (a scene), each with all the others as
                        obstacles, printed in pick order (best Q first); largest (the default)
                        plans the largest part alone and warns of the others
  --order clearing      with --objects all: pick the parts one after another, each planned with
                        only the parts not yet picked as obstacles ("pick", "assumed_gone");
                        q (the default) plans every part against all the others
Results are then in mm in the image frame (origin top-left, x right, y down, angles from +x toward
+y, i.e. clockwise on the screen), or with a camera in the work plane's frame; the RESULT adds
"image", "warnings" and "palm_px". A scene's
JSON is {"objects": [RESULT, ...], "warnings", "timing_ms"}.

REQUEST fields: object.polygon [[x, y], ...] (required), units, hand, search {from_deg, to_deg,
step_deg, alternative_separation_deg}, alternatives, quality {s_ind, s_th, s_p},
resolution_mm, coverage, raster, generator {implementation, alpha, beta, ...}.
`graspctl hand --local` lists every field with its default.
)";

constexpr std::string_view kEvaluateHelp =
    R"(Usage: graspctl evaluate [--server URL | --local] [--json] EVALUATE.json|-

Scores hand poses on an object as given (no motion): contacts, Q, feasibility. Prints a table
per pose; with --json {"grasps": [GRASP, ...], ...}.

  EVALUATE.json  the request file; - reads stdin
  --server URL   ask this graspd (default $GRASPD_URL)
  --local        evaluate in this process
  --json         print JSON instead of the table

EVALUATE fields: object, units, hand, quality, resolution_mm, coverage, raster, generator, and
poses [{"palm": {"x", "y", "angle_deg"}, "joints_deg": {"index": [t0, t1, t2], "thumb": [t4, t5]}}]
(palm x, y in mm whatever the units; joints within the hand's joint limits).
)";

constexpr std::string_view kQualityHelp =
    R"(Usage: graspctl quality [--server URL | --local] [--json] QUALITY.json|-

Scores explicit contacts in wrench space: first-order form closure, the Ferrari-Canny
epsilon (L1) without friction and with Coulomb friction mu, and the friction-cone hull volume.
Computed in this process unless --server is given (then POST /v1/quality). Prints a table; with
--json the metrics object (as GRASP.closure, contacts with link -1).

  QUALITY.json   the request file; - reads stdin
  --server URL   ask this graspd (GRASPD_URL is not used: local by default)
  --local        compute in this process (the default)
  --json         print JSON instead of the table

QUALITY fields: contacts [{"point": [x, y], "normal": [nx, ny]}, ...] (at least 2; inward
normals, any non-zero length), mu (default 0.5), reference [x, y] (default [0, 0]),
torque_scale (lambda, default 1).
)";

constexpr std::string_view kHandHelp = R"(Usage: graspctl hand [--server URL | --local] [--json]

Prints the default hand (link lengths, strip depth, joint limits, object extents) and every
other default constant: quality (eqs 5-6), raster, generator (Algorithm 1), search, limits.
Any of them may be overridden in a request under the same names.

  --server URL  ask this graspd (GET /v1/hand; default $GRASPD_URL)
  --local       read the defaults of this build
  --json    print JSON instead of one "path value" line per constant
)";

constexpr std::string_view kRenderHelp =
    R"(Usage: graspctl render [--server URL | --local] REQUEST.json|- (--out DIR | --svg F --png F --curve F --sheet F --wrench F)
       graspctl render [--server URL | --local] --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json] --out DIR

Plans as `graspctl plan` does (with --server graspd plans, the drawing is made here), then
draws the result:
  grasp.svg   the object, each link's inner (light) and outer (dark) strips, contacts, the palm
              frame and approach arrow, Q, xi_ind, xi_th and the approach angle
  grasp.png   the same picture as PNG
  curve.svg   Q against the approach angle, best and worst angles marked
  sheet.svg   the best grasp and two alternatives with their Q
  wrench.svg  the grasp's force space (the paper's Fig. 11): the wrench hull projected onto
              (fx, fy) and its section at torque 0, the contact forces, the origin and the
              circle of radius epsilon, frictionless and with friction
  result.json the RESULT (with --out only)

  --out DIR        write all of them into DIR (created if missing)
  --svg FILE       write just the grasp SVG (likewise --png, --curve, --sheet, --wrench);
                   combine freely
  --grasp K        draw alternative K instead of the best grasp (0, the default, is the best)
  --width N        picture width in px (default 640; the sheet 960, the force space 800)
  --y-up           draw +y upward (default: +y down, as in images)
  --threads N      worker threads, as for plan
  --image FILE, --pixels-per-mm, --fit-mm, --homography, --camera, --polarity, --threshold, --min-speck-px: as for plan
  --objects all    a scene: one picture of every part with its best grasp (scene.svg with --out,
                   or --svg FILE), and result.json with --out; --order clearing numbers the
                   parts in pick order and marks the parts each assumed gone
Prints the files written, one per line.
)";

constexpr std::string_view kBatchHelp =
    R"(Usage: graspctl batch [--server URL | --local] [--parallel N] [image options] FILE|DIR ...

Plans every request file given; a folder stands for its *.json files (sorted), and, when
--pixels-per-mm, --fit-mm, --homography or --camera is given, its images too (.png .jpg .jpeg
.bmp .tif .tiff .pgm .pbm .ppm .pnm), each planned with those image options. N requests run at
once.

Standard output: one JSON line per file, in the order they finish:
  {"file": F, "ok": true, "status": 200, "ms": T, "result": RESULT}
  {"file": F, "ok": false, "status": S, "ms": T, "problem": PROBLEM}   (status 0: no answer)
Standard error: a progress bar when it is a terminal (none when redirected), then a summary
table (file, status, Q, feasible, cache, ms) and the totals.

  --parallel N     requests in flight at once (default 4)
  --server URL     ask this graspd (default $GRASPD_URL); --local plans here (one thread each)
  --pixels-per-mm X, --fit-mm X, --homography H, --camera JSON, --polarity P, --threshold N, --min-speck-px N: as for plan
  --timeout-ms N, --retries N: as in `graspctl --help`
Exit code 0 when every file was planned, 6 when any failed, 2/4 as usual.
)";

constexpr std::string_view kHealthHelp = R"(Usage: graspctl health [--server URL] [--json]

Asks graspd GET /livez and GET /readyz and prints both answers (with --json as one object
{"live": ..., "ready": ...}). Exit code 0 when ready, 1 when alive but not ready (starting,
draining, overloaded), 5 when there is no answer.

  --server URL   the graspd (default $GRASPD_URL)
  --json         print JSON
)";

}  // namespace

std::string_view top_help() {
  return kTopHelp;
}

std::string_view help_of(const std::string& command) {
  if (command == "plan") return kPlanHelp;
  if (command == "evaluate") return kEvaluateHelp;
  if (command == "hand") return kHandHelp;
  if (command == "render") return kRenderHelp;
  if (command == "batch") return kBatchHelp;
  if (command == "health") return kHealthHelp;
  if (command == "quality") return kQualityHelp;
  return {};
}

}  // namespace grasp::client::cli
