// graspctl batch: many request files (or folders) planned in parallel, JSON Lines and a summary.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "cli_commands.h"
#include "cli_io.h"
#include "cli_outcome.h"
#include "grasp/api/elapsed.h"

namespace grasp::client::cli {
namespace {

using nlohmann::json;

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e :
       {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".pbm", ".ppm", ".pnm"})
    if (ext == e) return true;
  return false;
}

/// The batch's files: each FILE as given, each DIR's *.json (and images with image options),
/// sorted.
std::optional<std::vector<std::string>> batch_files(const Options& o, std::ostream& err) {
  std::vector<std::string> files;
  const bool images = o.image_options.contains("pixels_per_mm") ||
                      o.image_options.contains("fit_mm") || o.image_options.contains("camera");
  for (const std::string& arg : o.positional) {
    std::error_code ec;
    if (!std::filesystem::is_directory(arg, ec)) {
      files.push_back(arg);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(arg, ec)) {
      const auto& p = entry.path();
      if (!entry.is_regular_file()) continue;
      if (p.extension() == ".json" || (images && is_image_file(p))) found.push_back(p.string());
    }
    if (ec) {
      err << "graspctl: cannot list '" << arg << "': " << ec.message() << "\n";
      return std::nullopt;
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

struct BatchRow {
  std::string file;
  int status = 0;
  double q = 0;
  bool feasible = false;
  std::string cache;
  double ms = 0;
  bool ok = false;
};

void draw_progress(std::size_t done, std::size_t total, std::size_t failed, std::ostream& err) {
  constexpr std::size_t kWidth = 30;
  const std::size_t fill = total ? done * kWidth / total : kWidth;
  err << "\r[" << std::string(fill, '#') << std::string(kWidth - fill, '.') << "] " << done << "/"
      << total << (failed ? "  failed " + std::to_string(failed) : "") << std::flush;
}

void print_batch_summary(const std::vector<BatchRow>& rows, double wall_ms, std::ostream& err) {
  std::size_t width = 4;
  for (const auto& r : rows) width = std::max(width, r.file.size());
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %6s  %8s  %8s  %5s  %9s\n", static_cast<int>(width),
                "file", "status", "Q", "feasible", "cache", "ms");
  err << line;
  std::size_t failed = 0;
  for (const auto& r : rows) {
    if (!r.ok) ++failed;
    std::snprintf(line, sizeof line, "%-*s  %6d  %8s  %8s  %5s  %9.1f\n", static_cast<int>(width),
                  r.file.c_str(), r.status, r.ok ? std::to_string(r.q).substr(0, 8).c_str() : "-",
                  r.ok ? (r.feasible ? "yes" : "no") : "-", r.cache.empty() ? "-" : r.cache.c_str(),
                  r.ms);
    err << line;
  }
  std::snprintf(line, sizeof line, "%zu files: %zu planned, %zu failed in %.1f ms\n", rows.size(),
                rows.size() - failed, failed, wall_ms);
  err << line;
}

}  // namespace

int run_batch(const Options& o, std::ostream& out, std::ostream& err) {
  if (o.positional.empty()) return usage_error(err, "give request files or folders", o.command);
  if (!o.image.empty())
    return usage_error(err, "batch takes images as files, not --image", o.command);
  const auto files = batch_files(o, err);
  if (!files) return kExitIo;
  if (files->empty()) return usage_error(err, "no request files found", o.command);
  Options each = o;
  each.command = "plan";
  if (each.local) each.threads = 1;  // the parallelism is across files
  std::vector<BatchRow> rows(files->size());
  std::mutex mu;
  std::size_t next = 0, done = 0, failed = 0;
  const bool tty = &err == &std::cerr && isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    std::istringstream no_stdin;
    for (;;) {
      std::size_t k;
      {
        std::lock_guard lock(mu);
        if (next >= files->size()) return;
        k = next++;
      }
      const std::string& file = (*files)[k];
      const auto start = std::chrono::steady_clock::now();
      const bool image = is_image_file(file) && !o.image_options.empty();
      const Outcome r =
          image ? run_one(each, file, "", no_stdin) : run_one(each, "", file, no_stdin);
      BatchRow row{file, r.ok ? 200 : r.status, 0, false, "", api::ms_since(start), r.ok};
      json line = {{"file", file}, {"ok", r.ok}, {"status", row.status}, {"ms", row.ms}};
      if (r.ok) {
        row.q = r.body.at("best").value("q", 0.0);
        row.feasible = r.body.at("best").value("feasible", false);
        row.cache = r.body.value("cache", "");
        line["result"] = r.body;
      } else {
        line["problem"] =
            r.message.empty() ? r.body : json{{"title", "No answer"}, {"detail", r.message}};
      }
      std::lock_guard lock(mu);
      rows[k] = row;
      ++done;
      if (!r.ok) ++failed;
      out << line.dump(-1, ' ', false, json::error_handler_t::replace) << "\n" << std::flush;
      if (tty) draw_progress(done, files->size(), failed, err);
    }
  };
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(o.parallel), files->size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (tty) err << "\r\033[K";
  print_batch_summary(rows, api::ms_since(t0), err);
  if (const int code = write_output(out, err); code != kExitOk) return code;
  return failed ? kExitBatchFailed : kExitOk;
}

}  // namespace grasp::client::cli
