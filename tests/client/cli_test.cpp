#include "grasp/client/cli.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "grasp/client/executor.h"

namespace grasp::client {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// A 60 mm disc (64 vertices) with a coarse search: about 0.2 s per plan.
json disc_request() {
  json poly = json::array();
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * std::numbers::pi * k / 64;
    poly.push_back({30 * std::cos(a), 30 * std::sin(a)});
  }
  return {{"object", {{"polygon", poly}}},
          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
}

struct CliRun {
  int code = -1;
  std::string out, err;
};

CliRun cli(const std::vector<std::string>& args, const std::string& stdin_text = "") {
  std::vector<std::string> argv = {"graspctl"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::istringstream in(stdin_text);
  std::ostringstream out, err;
  CliRun r;
  r.code = run_cli(argv, in, out, err);
  r.out = out.str();
  r.err = err.str();
  return r;
}

bool has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

/// A fresh directory for this test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("graspctl_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

json without_timing(json j) {
  j.erase("timing_ms");
  return j;
}

// ------------------------------------------------------------------ plan

TEST(GraspctlPlan, LocalJsonPrintsTheResult) {
  TempDir dir;
  const std::string file = dir.write("disc.json", disc_request().dump());
  const CliRun r = cli({"plan", "--local", "--json", file});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  const json result = json::parse(r.out);
  EXPECT_EQ(result["curve"].size(), 36u);
  EXPECT_TRUE(result["best"].contains("q"));
  EXPECT_EQ(result["best"]["links"].size(), 6u);
  EXPECT_EQ(r.out, result.dump(2) + "\n");  // pretty-printed, 2-space indent
}

TEST(GraspctlPlan, TableShowsTheBestGraspAndAlternatives) {
  const CliRun r = cli({"plan", "--local", "-"}, disc_request().dump());
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const CliRun j = cli({"plan", "--local", "--json", "-"}, disc_request().dump());
  const json result = json::parse(j.out);
  char q[32];
  std::snprintf(q, sizeof q, "%.6f", result["best"]["q"].get<double>());
  EXPECT_TRUE(has(r.out, "best grasp")) << r.out;
  EXPECT_TRUE(has(r.out, std::string("Q          ") + q)) << r.out;
  EXPECT_TRUE(has(r.out, "xi_ind")) << r.out;
  EXPECT_TRUE(has(r.out, "index_distal")) << r.out;
  EXPECT_TRUE(has(r.out, "thumb_proximal")) << r.out;
  EXPECT_TRUE(has(r.out, "alternatives (" + std::to_string(result["alternatives"].size()) + ")"))
      << r.out;
  EXPECT_TRUE(has(r.out, "  #1  approach")) << r.out;
  // The refinement of the best grasp: its start's Q and the poses scored.
  ASSERT_TRUE(result["best"]["refinement"]["refined"].get<bool>());
  std::snprintf(q, sizeof q, "%.6f", result["best"]["refinement"]["q_before"].get<double>());
  EXPECT_TRUE(has(r.out, std::string("refined    Q ") + q + " -> ")) << r.out;
  EXPECT_TRUE(has(r.out, std::to_string(result["best"]["refinement"]["evaluations"].get<int>()) +
                             " poses scored"))
      << r.out;
}

TEST(GraspctlPlan, DashReadsStdin) {
  const CliRun r = cli({"plan", "--local", "--json", "-"}, disc_request().dump());
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(json::parse(r.out).contains("contour_hash"));
}

TEST(GraspctlPlan, ThreadCountDoesNotChangeTheResult) {
  const std::string body = disc_request().dump();
  const CliRun one = cli({"plan", "--local", "--json", "--threads", "1", "-"}, body);
  const CliRun three = cli({"plan", "--local", "--json", "--threads=3", "-"}, body);
  ASSERT_EQ(one.code, kExitOk) << one.err;
  ASSERT_EQ(three.code, kExitOk) << three.err;
  EXPECT_EQ(without_timing(json::parse(one.out)), without_timing(json::parse(three.out)));
}

TEST(GraspctlPlan, InvalidRequestExits3WithProblemJsonOnStderr) {
  json request = disc_request();
  request["serch"] = {{"step_deg", 1}};
  const CliRun r = cli({"plan", "--local", "-"}, request.dump());
  EXPECT_EQ(r.code, kExitInvalidRequest);
  EXPECT_EQ(r.out, "");
  const json problem = json::parse(r.err);
  EXPECT_EQ(problem["status"], 400);
  EXPECT_EQ(problem["type"], "/problems/invalid-request");
  EXPECT_EQ(problem["pointer"], "/serch");
}

TEST(GraspctlPlan, UnplannableValuesExit3Too) {
  json request = disc_request();
  request["search"]["step_deg"] = 0;
  const CliRun r = cli({"plan", "--local", "-"}, request.dump());
  EXPECT_EQ(r.code, kExitInvalidRequest);
  EXPECT_EQ(json::parse(r.err)["status"], 422);
}

TEST(GraspctlPlan, MalformedJsonExits3) {
  const CliRun r = cli({"plan", "--local", "-"}, "{\"object\": [");
  EXPECT_EQ(r.code, kExitInvalidRequest);
  EXPECT_EQ(json::parse(r.err)["type"], "/problems/malformed-json");
}

TEST(GraspctlPlan, MissingFileExits4) {
  TempDir dir;
  const std::string missing = (dir.path() / "nope.json").string();
  const CliRun r = cli({"plan", "--local", missing});
  EXPECT_EQ(r.code, kExitIo);
  EXPECT_TRUE(has(r.err, missing)) << r.err;
  EXPECT_TRUE(has(r.err, "No such file")) << r.err;
}

TEST(GraspctlPlan, DirectoryExits4) {
  TempDir dir;
  EXPECT_EQ(cli({"plan", "--local", dir.path().string()}).code, kExitIo);
}

TEST(GraspctlPlan, WithoutLocalOrServerSaysWhereToPlan) {
  unsetenv("GRASPD_URL");
  const CliRun r = cli({"plan", "-"}, disc_request().dump());
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_TRUE(has(r.err, "--server URL (or set GRASPD_URL)")) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(cli({"plan", "--local", "--server", "http://x", "-"}).code, kExitUsage);
  EXPECT_EQ(cli({"health", "--local"}).code, kExitUsage);
}

TEST(GraspctlRemote, NoAnswerExits5) {
  const CliRun r = cli({"plan", "--server", "http://127.0.0.1:1", "-"}, disc_request().dump());
  EXPECT_EQ(r.code, kExitUnavailable) << r.err;
  EXPECT_TRUE(has(r.err, "no answer")) << r.err;
  EXPECT_EQ(cli({"health", "--server", "http://127.0.0.1:1"}).code, kExitUnavailable);
  EXPECT_EQ(cli({"hand", "--server", "http://127.0.0.1:1"}).code, kExitUnavailable);
}

TEST(GraspctlBatch, LocalFolderJsonLinesAndSummary) {
  TempDir dir;
  std::ofstream(dir.path() / "a.json") << disc_request().dump();
  std::ofstream(dir.path() / "b.json") << R"({"object": {"polygon": [[0, 0], [1, 1]]}})";
  const CliRun r = cli({"batch", "--local", "--parallel", "2", dir.path().string()});
  EXPECT_EQ(r.code, kExitBatchFailed) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  int ok = 0, failed = 0;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    (j["ok"].get<bool>() ? ok : failed)++;
    if (!j["ok"].get<bool>()) {
      EXPECT_EQ(j["status"], 422) << line;
    }
  }
  EXPECT_EQ(ok, 1);
  EXPECT_EQ(failed, 1);
  EXPECT_TRUE(has(r.err, "2 files: 1 planned, 1 failed")) << r.err;
  EXPECT_FALSE(has(r.err, "\r")) << "no progress bar when stderr is not a terminal";
  fs::remove(dir.path() / "b.json");
  EXPECT_EQ(cli({"batch", "--local", dir.path().string()}).code, kExitOk);
  EXPECT_EQ(cli({"batch", "--local"}).code, kExitUsage);
  EXPECT_EQ(cli({"batch", "--local", "--parallel", "0", "x"}).code, kExitUsage);
}

TEST(GraspctlPlan, UsageErrorsExit2) {
  EXPECT_EQ(cli({"plan", "--local"}).code, kExitUsage);  // no file
  EXPECT_EQ(cli({"plan", "--local", "a.json", "b.json"}).code, kExitUsage);
  EXPECT_EQ(cli({"plan", "--local", "--fast", "a.json"}).code, kExitUsage);
  EXPECT_EQ(cli({"plan", "--local", "--threads", "0", "a.json"}).code, kExitUsage);
  EXPECT_EQ(cli({"plan", "--local", "--threads", "x", "a.json"}).code, kExitUsage);
  EXPECT_EQ(cli({"plan", "--local", "a.json", "--threads"}).code, kExitUsage);
  const CliRun r = cli({"plan", "--local", "--bogus", "a.json"});
  EXPECT_TRUE(has(r.err, "unknown option '--bogus'")) << r.err;
}

TEST(GraspctlOptions, BadOptionsNameTheOptionAndExit2) {
  struct Case {
    std::vector<std::string> args;
    const char* says;
  };
  const Case cases[] = {
      {{"plan", "--local", "--threads", "x", "a.json"},
       "--threads: must be a whole number in [1, 1024], got 'x'"},
      {{"plan", "--local", "a.json", "--threads"}, "--threads needs a value"},
      {{"plan", "--local", "--server", "http://x", "a.json"}, "--local excludes --server"},
      {{"evaluate", "--local", "--threads", "2", "a.json"},
       "unknown option '--threads' for evaluate"},
      {{"plan", "--local", "--image", "a.png", "--pixels-per-mm", "inf"},
       "--pixels-per-mm: must be a number, got 'inf'"},
      {{"plan", "--local", "--image", "a.png", "--homography", "1,0,0,0,1,0"},
       "--homography: must be nine numbers, row by row"},
      {{"plan", "--local", "--image", "a.png", "--camera", "4"}, "--camera: must be a JSON object"},
      {{"render", "--local", "--width=-1", "a.json"}, "--width: must be a whole number in [0, "},
      {{"batch", "--local", "--parallel", "257", "a.json"},
       "--parallel: must be a whole number in [1, 256]"},
      {{"--local", "plan", "a.json"}, "unknown option '--local' (options follow the command)"},
      {{"help", "plan", "render"}, "help takes at most one command"},
  };
  for (const Case& c : cases) {
    const CliRun r = cli(c.args);
    EXPECT_EQ(r.code, kExitUsage) << c.says;
    EXPECT_TRUE(has(r.err, c.says)) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(GraspctlPlan, HomographyPlansInThePlanesMillimetres) {
  TempDir dir;
  // A 200 x 160 px grey map, a 100 x 60 px dark block at (50, 50) px.
  std::string pgm = "P5 200 160 255\n";
  for (int r = 0; r < 160; ++r) {
    for (int c = 0; c < 200; ++c) pgm += (r >= 50 && r < 110 && c >= 50 && c < 150) ? '\0' : '\xff';
  }
  const std::string image = dir.write("block.pgm", pgm);
  const std::string request = dir.write("coarse.json", R"({"search": {"step_deg": 30}})");
  // Pixels to mm: 4 px/mm, the plane's origin at pixel (100, 80).
  const CliRun r = cli({"plan", "--local", "--json", "--image", image, "--homography",
                        "0.25,0,-25,0,0.25,-20,0,0,1", request});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const json out = json::parse(r.out);
  EXPECT_NEAR(out["object"]["centroid"][0].get<double>(), 0, 1e-3);
  EXPECT_NEAR(out["object"]["centroid"][1].get<double>(), 0, 1e-3);
  ASSERT_TRUE(out["image"].contains("camera"));
  const json& palm = out["best"]["palm"];
  EXPECT_NEAR(out["best"]["palm_px"][0].get<double>(), 100 + 4 * palm["x"].get<double>(), 1e-9);
  EXPECT_NEAR(out["best"]["palm_px"][1].get<double>(), 80 + 4 * palm["y"].get<double>(), 1e-9);
}

TEST(GraspctlOptions, BothValueFormsAndTheLastOfARepeatedOption) {
  TempDir dir;
  const std::string file = (dir.path() / "disc.json").string();
  std::ofstream(file) << disc_request().dump();
  const CliRun r = cli({"plan", "--local", "--json", "--threads=2", "--threads", "3", file});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(json::parse(r.out).contains("best"));
  const std::string svg = (dir.path() / "grasp.svg").string();
  const CliRun w = cli({"render", "--local", "--width", "100", "--width=200", "--svg", svg, file});
  ASSERT_EQ(w.code, kExitOk) << w.err;
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(has(text, "width=\"200.00\"")) << text.substr(0, 300);
}

// ------------------------------------------------------------------ evaluate, hand

TEST(GraspctlEvaluate, PrintsGraspsForThePoses) {
  json request = disc_request();
  request.erase("search");
  request["poses"] = {{{"palm", {{"x", 0}, {"y", -31}, {"angle_deg", 90}}},
                       {"joints_deg", {{"index", {0, 45, 45}}, {"thumb", {45, 45}}}}},
                      {{"palm", {{"x", 0}, {"y", -40}, {"angle_deg", 90}}},
                       {"joints_deg", {{"index", {0, 0, 0}}, {"thumb", {0, 0}}}}}};
  const CliRun r = cli({"evaluate", "--local", "--json", "-"}, request.dump());
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const json out = json::parse(r.out);
  ASSERT_EQ(out["grasps"].size(), 2u);
  EXPECT_EQ(out["grasps"][1]["palm"]["y"], -40);
  const CliRun table = cli({"evaluate", "--local", "-"}, request.dump());
  ASSERT_EQ(table.code, kExitOk) << table.err;
  EXPECT_TRUE(has(table.out, "pose 1")) << table.out;
}

TEST(GraspctlEvaluate, SearchFieldIsRejected) {
  const CliRun r = cli({"evaluate", "--local", "-"}, disc_request().dump());
  EXPECT_EQ(r.code, kExitInvalidRequest);
}

TEST(GraspctlHand, PrintsEveryDefault) {
  const CliRun j = cli({"hand", "--local", "--json"});
  ASSERT_EQ(j.code, kExitOk) << j.err;
  const json d = json::parse(j.out);
  EXPECT_EQ(d["hand"]["link_length_mm"]["palm"], 80.0);
  for (const char* section : {"hand", "quality", "generator", "raster", "search", "limits"}) {
    EXPECT_TRUE(d.contains(section)) << section;
  }
  const CliRun t = cli({"hand", "--local"});
  ASSERT_EQ(t.code, kExitOk);
  EXPECT_TRUE(has(t.out, "hand.strip_mm")) << t.out;
  EXPECT_TRUE(has(t.out, "quality.s_ind")) << t.out;
  EXPECT_TRUE(has(t.out, "generator.alpha")) << t.out;
  EXPECT_EQ(cli({"hand", "--local", "extra"}).code, kExitUsage);
  unsetenv("GRASPD_URL");
  EXPECT_EQ(cli({"hand"}).code, kExitUsage);
}

// ------------------------------------------------------------------ help

TEST(GraspctlHelp, TopLevelDocumentsCommandsExitCodesAndEnvironment) {
  for (const char* flag : {"--help", "-h"}) {
    const CliRun r = cli({flag});
    EXPECT_EQ(r.code, kExitOk);
    for (const char* text :
         {"plan", "evaluate", "hand", "Exit codes", "GRASPD_URL", "GRASPD_API_TOKEN",
          "  3  invalid request", "  4  I/O error", "  5  no answer", "  6  batch"}) {
      EXPECT_TRUE(has(r.out, text)) << flag << " lacks " << text;
    }
  }
  EXPECT_EQ(cli({"help"}).out, cli({"--help"}).out);
}

TEST(GraspctlHelp, EverySubcommandHasHelp) {
  for (const char* cmd : {"plan", "evaluate", "hand", "render", "batch", "health"}) {
    for (const char* flag : {"--help", "-h"}) {
      const CliRun r = cli({cmd, flag});
      EXPECT_EQ(r.code, kExitOk) << cmd << " " << flag;
      EXPECT_TRUE(has(r.out, std::string("Usage: graspctl ") + cmd)) << r.out;
      EXPECT_EQ(r.err, "");
    }
    EXPECT_EQ(cli({"help", cmd}).out, cli({cmd, "--help"}).out);
  }
  EXPECT_TRUE(has(cli({"plan", "--help"}).out, "--threads"));
}

TEST(GraspctlHelp, UnknownCommandAndNoCommandExit2) {
  EXPECT_EQ(cli({}).code, kExitUsage);
  const CliRun r = cli({"plna", "--local"});
  EXPECT_EQ(r.code, kExitUsage);
  EXPECT_TRUE(has(r.err, "unknown command 'plna'")) << r.err;
  EXPECT_EQ(cli({"--frobnicate"}).code, kExitUsage);
  EXPECT_EQ(cli({"help", "nope"}).code, kExitUsage);
}

// ------------------------------------------------------------------ executor

TEST(ThreadExecutor, RunsEveryIndexExactlyOnce) {
  for (unsigned threads : {1u, 2u, 5u}) {
    std::vector<std::atomic<int>> hits(1000);
    thread_executor(threads)(hits.size(), [&](std::size_t k) { hits[k].fetch_add(1); });
    for (std::size_t k = 0; k < hits.size(); ++k)
      ASSERT_EQ(hits[k].load(), 1) << threads << " threads, k " << k;
  }
  thread_executor(4)(0, [](std::size_t) { FAIL() << "no index to run"; });
}

TEST(ThreadExecutor, RethrowsTheBodysException) {
  EXPECT_THROW(thread_executor(3)(100,
                                  [](std::size_t k) {
                                    if (k == 42) throw std::runtime_error("boom");
                                  }),
               std::runtime_error);
}

// ------------------------------------------------------------------ the real program

struct Process {
  int code = -1;
  std::string out;
};

Process run_program(const std::string& args) {
  Process p;
  std::FILE* pipe = ::popen((std::string(GRASPCTL_PATH) + " " + args).c_str(), "r");
  if (pipe == nullptr) return p;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) p.out.append(buf, n);
  const int status = ::pclose(pipe);
  p.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return p;
}

TEST(GraspctlProgram, PlansARequestFileEndToEnd) {
  TempDir dir;
  const std::string file = dir.write("disc.json", disc_request().dump());
  const Process p = run_program("plan --local --json --threads 2 '" + file + "'");
  ASSERT_EQ(p.code, 0) << p.out;
  const json result = json::parse(p.out);
  EXPECT_EQ(result["curve"].size(), 36u);
  EXPECT_EQ(result["best"]["links"].size(), 6u);
  // The same bytes as the in-process CLI, timing aside.
  const CliRun in_process = cli({"plan", "--local", "--json", file});
  EXPECT_EQ(without_timing(result), without_timing(json::parse(in_process.out)));
}

TEST(GraspctlProgram, ExitCodesReachTheShell) {
  TempDir dir;
  const std::string bad = dir.write("bad.json", R"({"object": {"polygon": []}, "serch": {}})");
  const std::string err_file = (dir.path() / "stderr.txt").string();
  const Process p = run_program("plan --local '" + bad + "' 2> '" + err_file + "'");
  EXPECT_EQ(p.code, 3);
  std::ifstream err(err_file);
  const json problem = json::parse(err);
  EXPECT_EQ(problem["status"], 400);
  EXPECT_EQ(
      run_program("plan --local '" + (dir.path() / "missing.json").string() + "' 2>/dev/null").code,
      4);
  EXPECT_EQ(run_program("plan 2>/dev/null").code, 2);
  EXPECT_EQ(run_program("--help").code, 0);
}

}  // namespace
}  // namespace grasp::client

namespace grasp::client {
namespace {

TEST(GraspctlQuality, LocalByDefaultTableJsonAndHelp) {
  unsetenv("GRASPD_URL");
  const json four = {{"contacts",
                      {{{"point", {1, 0.5}}, {"normal", {-1, 0}}},
                       {{"point", {-1, -0.5}}, {"normal", {1, 0}}},
                       {{"point", {0.5, 1}}, {"normal", {0, -1}}},
                       {{"point", {-0.5, -1}}, {"normal", {0, 1}}}}},
                     {"mu", 0}};
  TempDir dir;
  const std::string file = dir.write("four.json", four.dump());
  const CliRun j = cli({"quality", "--json", file});
  ASSERT_EQ(j.code, kExitOk) << j.err;
  const json m = json::parse(j.out);
  EXPECT_TRUE(m["form_closure"].get<bool>());
  EXPECT_NEAR(m["epsilon_frictionless"].get<double>(), 0.35355, 1e-4);
  const CliRun t = cli({"quality", file});
  ASSERT_EQ(t.code, kExitOk) << t.err;
  EXPECT_TRUE(has(t.out, "form_closure          true")) << t.out;
  EXPECT_TRUE(has(t.out, "epsilon_frictionless")) << t.out;
  const CliRun bad =
      cli({"quality", "-"}, R"({"contacts": [{"point": [0, 0], "normal": [1, 0]}]})");
  EXPECT_EQ(bad.code, kExitInvalidRequest);
  EXPECT_TRUE(has(bad.err, "/contacts")) << bad.err;
  const CliRun h = cli({"quality", "--help"});
  EXPECT_EQ(h.code, kExitOk);
  EXPECT_TRUE(has(h.out, "Usage: graspctl quality")) << h.out;
  EXPECT_TRUE(has(cli({"--help"}).out, "quality"));
}

TEST(GraspctlRender, WrenchWritesTheForceSpaceAndOutDirHasIt) {
  TempDir dir;
  const std::string file = dir.write("disc.json", disc_request().dump());
  const std::string wrench = (dir.path() / "w.svg").string();
  const CliRun r = cli({"render", "--local", file, "--wrench", wrench, "--width", "700"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(r.out, wrench + "\n");  // only the file asked for
  std::ifstream in(wrench);
  const std::string svg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(has(svg, "<svg")) << svg.substr(0, 200);
  EXPECT_TRUE(has(svg, "width=\"700.00\""));
  EXPECT_TRUE(has(svg, "id=\"frictionless\""));
  EXPECT_TRUE(has(svg, "id=\"friction\""));
  EXPECT_TRUE(has(svg, "Force space (Fig. 11)"));
  // --out writes it as wrench.svg beside the others.
  const fs::path out = dir.path() / "out";
  const CliRun all = cli({"render", "--local", file, "--out", out.string()});
  ASSERT_EQ(all.code, kExitOk) << all.err;
  EXPECT_TRUE(has(all.out, (out / "wrench.svg").string())) << all.out;
  EXPECT_TRUE(fs::exists(out / "wrench.svg"));
  EXPECT_TRUE(has(cli({"render", "--help"}).out, "--wrench"));
}

}  // namespace
}  // namespace grasp::client
