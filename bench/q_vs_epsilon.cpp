// q_vs_epsilon: the paper's Q against the Ferrari-Canny epsilon over the MPEG-7 set
// (docs/method.md, "Q and epsilon over MPEG-7").
//
//   q_vs_epsilon [DIR] [--threads N] [--fit-mm X] [--csv FILE] [--plot FILE] [--limit N]
//   q_vs_epsilon --from-csv FILE [--plot FILE]
//   q_vs_epsilon [DIR] --cases A.png,B.png,... --figures OUTDIR
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. Each PNG is planned as mpeg7_validate plans it (vision::plan_image with
// {"image": {"fit_mm": 60}}, the default search, N threads, default 2), and the best grasp's
// Q, epsilon (frictionless and mu = 0.5), form closure and contact count go into the CSV.
// Prints the counts and the Pearson and Spearman correlations of Q with both epsilons, and
// writes a scatter plot SVG. --from-csv redraws the plot and the figures from an earlier CSV
// without planning. --cases re-plans the named files and writes OUTDIR/<stem>-grasp.svg and
// OUTDIR/<stem>-wrench.svg for each (the Fig. 12 style cases of docs/method.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.h"
#include "camera_capture.h"  // tests/support
#include "grasp/api/response.h"
#include "grasp/client/executor.h"
#include "grasp/render/render.h"
#include "grasp/vision/image.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kDeadlineSeconds = 30.0;  // a hang guard, as in mpeg7_validate

struct Args {
  std::string dir = "../shared/data/mpeg7";
  unsigned threads = 2;
  double fit_mm = 60;
  std::string csv = "docs/figures/q_vs_epsilon.csv";
  std::string plot = "docs/figures/q_vs_epsilon.svg";
  std::string from_csv;
  std::vector<std::string> cases;
  std::string figures = "docs/figures";
  std::size_t limit = 0;  // 0: all
};

struct Row {
  std::string name;
  double q = 0, eps0 = 0, eps = 0, mu = 0;
  bool form_closure = false, feasible = false;
  int contacts = 0;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);)
    if (!part.empty()) out.push_back(part);
  return out;
}

bool parse_args(int argc, char** argv, Args& a) {
  std::size_t threads = a.threads;
  std::vector<std::string> dirs;
  const bool ok =
      grasp::bench::Flags("q_vs_epsilon")
          .option("--threads", "planning threads (default 2)", &threads)
          .option("--fit-mm", "the silhouettes' size, mm (default 60)", &a.fit_mm)
          .option("--csv", "the table written (default docs/figures/q_vs_epsilon.csv)", &a.csv)
          .option("--plot", "the plot written (default docs/figures/q_vs_epsilon.svg)", &a.plot)
          .option("--from-csv", "plot a table written before instead of planning", &a.from_csv)
          .option("--cases", "A.png,B.png: draw these silhouettes' grasps and force spaces",
                  [&](const std::string& t) { a.cases = split(t, ','); })
          .option("--figures", "where --cases draws (default docs/figures)", &a.figures)
          .option("--limit", "at most this many silhouettes (default all)", &a.limit)
          .positional("[DIR]")
          .parse(argc, argv, &dirs);
  a.threads = static_cast<unsigned>(std::max<std::size_t>(1, threads));
  if (!dirs.empty()) a.dir = dirs.back();
  return ok;
}

using grasp::bench::fixed;
using grasp::bench::read_file;

grasp::api::ApiResult<json> plan(const fs::path& file, const Args& args,
                                 const grasp::Executor& exec) {
  const json options = {{"image", {{"fit_mm", args.fit_mm}}}};
  const auto deadline = Clock::now() + std::chrono::duration<double>(kDeadlineSeconds);
  return grasp::vision::plan_image(read_file(file), "image/png", options, exec,
                                   [&] { return Clock::now() > deadline; });
}

Row row_of(const std::string& name, const json& result) {
  const json& best = result.at("best");
  const json& c = best.at("closure");
  Row r;
  r.name = name;
  r.q = best.at("q").get<double>();
  r.feasible = best.at("feasible").get<bool>();
  r.form_closure = c.at("form_closure").get<bool>();
  r.eps0 = c.at("epsilon_frictionless").get<double>();
  r.eps = c.at("epsilon").get<double>();
  r.mu = c.at("mu").get<double>();
  r.contacts = static_cast<int>(c.at("contacts").size());
  return r;
}

// ---------------------------------------------------------------- CSV

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::ofstream out(path);
  out << "name,q,epsilon_frictionless,epsilon_mu,mu,form_closure,contacts,feasible\n";
  for (const Row& r : rows) {
    out << r.name << "," << fixed(r.q, 4) << "," << fixed(r.eps0, 5) << "," << fixed(r.eps, 5)
        << "," << fixed(r.mu, 2) << "," << (r.form_closure ? 1 : 0) << "," << r.contacts << ","
        << (r.feasible ? 1 : 0) << "\n";
  }
}

std::vector<Row> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::vector<Row> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const auto f = split(line, ',');
    if (f.size() < 8) continue;
    Row r;
    r.name = f[0];
    r.q = std::stod(f[1]);
    r.eps0 = std::stod(f[2]);
    r.eps = std::stod(f[3]);
    r.mu = std::stod(f[4]);
    r.form_closure = f[5] == "1";
    r.contacts = std::stoi(f[6]);
    r.feasible = f[7] == "1";
    rows.push_back(r);
  }
  return rows;
}

// ---------------------------------------------------------------- statistics

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sxy += (x[k] - mx) * (y[k] - my);
    sxx += (x[k] - mx) * (x[k] - mx);
    syy += (y[k] - my) * (y[k] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

/// Ranks 1..n, ties sharing their average rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) out[order[k]] = rank;
    i = j + 1;
  }
  return out;
}

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  return pearson(ranks(x), ranks(y));
}

struct Correlations {
  std::size_t n = 0;
  double pearson = 0, spearman = 0;
};

template <typename Pick, typename Keep>
Correlations correlate(const std::vector<Row>& rows, Pick pick, Keep keep) {
  std::vector<double> q, e;
  for (const Row& r : rows) {
    if (!keep(r)) continue;
    q.push_back(r.q);
    e.push_back(pick(r));
  }
  Correlations c;
  c.n = q.size();
  if (c.n > 2) {
    c.pearson = pearson(q, e);
    c.spearman = spearman(q, e);
  }
  return c;
}

// ---------------------------------------------------------------- the scatter plot

struct Panel {
  std::string title, y_label;
  double (*pick)(const Row&);
  Correlations all;
};

std::string svg_text(double x, double y, double size, const std::string& s,
                     const std::string& extra = {}) {
  return "<text x=\"" + fixed(x, 1) + "\" y=\"" + fixed(y, 1) + "\" font-size=\"" + fixed(size, 1) +
         "\"" + (extra.empty() ? "" : " " + extra) + ">" + s + "</text>\n";
}

/// One panel at (x0, y0), w x h px: Q on x in [0, 1], epsilon on y in [0, y_max].
std::string panel_svg(const Panel& p, const std::vector<Row>& rows, double x0, double y0, double w,
                      double h, double y_max, const std::string& id) {
  const double left = x0 + 58, right = x0 + w - 12, top = y0 + 40, bottom = y0 + h - 46;
  auto px = [&](double q) { return left + q * (right - left); };
  auto py = [&](double e) { return bottom - e / y_max * (bottom - top); };
  std::string out = "<g id=\"" + id + "\">\n";
  out += svg_text(left, y0 + 16, 14, p.title, "font-weight=\"bold\"");
  out += svg_text(left, y0 + 32, 12,
                  "Pearson r = " + fixed(p.all.pearson, 3) + ", Spearman \u03C1 = " +
                      fixed(p.all.spearman, 3) + " (n = " + std::to_string(p.all.n) + ")",
                  "fill=\"#444444\"");
  for (int k = 0; k <= 10; k += 2) {
    const double v = k / 10.0;
    out += "<line x1=\"" + fixed(px(v), 1) + "\" y1=\"" + fixed(top, 1) + "\" x2=\"" +
           fixed(px(v), 1) + "\" y2=\"" + fixed(bottom, 1) + "\" stroke=\"#e6e6e6\"/>\n";
    out += svg_text(px(v), bottom + 16, 11, fixed(v, 1), "text-anchor=\"middle\"");
  }
  const double step = y_max > 0.3 ? 0.1 : 0.05;
  for (double v = 0; v <= y_max + 1e-9; v += step) {
    out += "<line x1=\"" + fixed(left, 1) + "\" y1=\"" + fixed(py(v), 1) + "\" x2=\"" +
           fixed(right, 1) + "\" y2=\"" + fixed(py(v), 1) + "\" stroke=\"#e6e6e6\"/>\n";
    out += svg_text(left - 6, py(v) + 4, 11, fixed(v, 2), "text-anchor=\"end\"");
  }
  out += "<rect x=\"" + fixed(left, 1) + "\" y=\"" + fixed(top, 1) + "\" width=\"" +
         fixed(right - left, 1) + "\" height=\"" + fixed(bottom - top, 1) +
         "\" fill=\"none\" stroke=\"#444444\"/>\n";
  out += svg_text(0.5 * (left + right), bottom + 36, 13, "Q (paper, eq. 1) of the best grasp",
                  "text-anchor=\"middle\"");
  const double ly = 0.5 * (top + bottom);
  out += svg_text(x0 + 16, ly, 13, p.y_label,
                  "text-anchor=\"middle\" transform=\"rotate(-90 " + fixed(x0 + 16, 1) + " " +
                      fixed(ly, 1) + ")\"");
  std::string open, closed;
  for (const Row& r : rows) {
    const std::string dot = "<circle cx=\"" + fixed(px(r.q), 1) + "\" cy=\"" +
                            fixed(py(std::min(p.pick(r), y_max)), 1) + "\" r=\"2.2\"/>\n";
    (r.form_closure ? closed : open) += dot;
  }
  out += "<g class=\"not-form-closure\" fill=\"#969696\" fill-opacity=\"0.55\">\n" + open +
         "</g>\n<g class=\"form-closure\" fill=\"#2171b5\" fill-opacity=\"0.6\">\n" + closed +
         "</g>\n";
  return out + "</g>\n";
}

double eps0_of(const Row& r) {
  return r.eps0;
}
double eps_of(const Row& r) {
  return r.eps;
}

void write_plot(const std::vector<Row>& rows, const std::string& path, double mu) {
  auto all = [](const Row&) { return true; };
  Panel left{"\u03B5 without friction", "\u03B5 (frictionless)", eps0_of,
             correlate(rows, eps0_of, all)};
  Panel right{"\u03B5 with friction, \u03BC = " + fixed(mu, 1),
              "\u03B5 (\u03BC = " + fixed(mu, 1) + ")", eps_of, correlate(rows, eps_of, all)};
  double y_max = 0;
  for (const Row& r : rows) y_max = std::max({y_max, r.eps0, r.eps});
  y_max = std::max(0.1, std::ceil(y_max * 20.0) / 20.0);
  const double w = 960, h = 470, pw = w / 2;
  std::string out =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "version=\"1.1\" width=\"960\" height=\"470\" viewBox=\"0 0 960 470\" "
      "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" "
      "height=\"100%\" fill=\"#ffffff\"/>\n";
  out += panel_svg(left, rows, 0, 0, pw, h - 24, y_max, "frictionless");
  out += panel_svg(right, rows, pw, 0, pw, h - 24, y_max, "friction");
  std::size_t closed = 0;
  for (const Row& r : rows) closed += r.form_closure ? 1 : 0;
  out += "<circle cx=\"64\" cy=\"454\" r=\"4\" fill=\"#2171b5\"/>\n" +
         svg_text(72, 458, 12,
                  "form closure (" + std::to_string(closed) + " of " + std::to_string(rows.size()) +
                      ")") +
         "<circle cx=\"264\" cy=\"454\" r=\"4\" fill=\"#969696\"/>\n" +
         svg_text(272, 458, 12,
                  "no form closure (" + std::to_string(rows.size() - closed) +
                      ") \u00B7 best grasp of each MPEG-7 silhouette, fit to 60 mm") +
         "</svg>\n";
  std::ofstream(path) << out;
}

// ---------------------------------------------------------------- report

void report(const std::vector<Row>& rows) {
  std::size_t closed = 0, eps0 = 0, eps = 0, feasible = 0, thin = 0;
  for (const Row& r : rows) {
    closed += r.form_closure ? 1 : 0;
    eps0 += r.eps0 > 0 ? 1 : 0;
    eps += r.eps > 0 ? 1 : 0;
    feasible += r.feasible ? 1 : 0;
    thin += r.contacts < 4 ? 1 : 0;
  }
  std::cout << rows.size() << " objects; best grasp feasible " << feasible << "; form closure "
            << closed << "; epsilon frictionless > 0 " << eps0 << "; epsilon (mu) > 0 " << eps
            << "; fewer than 4 contacts " << thin << "\n";
  auto all = [](const Row&) { return true; };
  auto fc = [](const Row& r) { return r.form_closure; };
  const struct {
    const char* what;
    Correlations c;
  } lines[] = {
      {"Q vs epsilon frictionless, all", correlate(rows, eps0_of, all)},
      {"Q vs epsilon (mu), all", correlate(rows, eps_of, all)},
      {"Q vs epsilon frictionless, form closure only", correlate(rows, eps0_of, fc)},
      {"Q vs epsilon (mu), form closure only", correlate(rows, eps_of, fc)},
  };
  for (const auto& l : lines) {
    std::cout << l.what << ": n " << l.c.n << ", Pearson " << fixed(l.c.pearson, 3) << ", Spearman "
              << fixed(l.c.spearman, 3) << "\n";
  }
  // Candidates for the Fig. 12 style cases: form closure with a poor Q, and a good Q without.
  std::vector<Row> sorted = rows;
  std::sort(sorted.begin(), sorted.end(), [](const Row& a, const Row& b) { return a.q < b.q; });
  std::cout << "lowest Q in form closure:";
  int shown = 0;
  for (const Row& r : sorted) {
    if (r.form_closure && shown++ < 5)
      std::cout << " " << r.name << " (Q " << fixed(r.q, 3) << ", e0 " << fixed(r.eps0, 3) << ", e "
                << fixed(r.eps, 3) << ")";
  }
  std::cout << "\nhighest Q without form closure:";
  shown = 0;
  for (std::size_t i = sorted.size(); i-- > 0;) {  // highest Q first
    const auto& row = sorted[i];
    if (!row.form_closure && shown++ < 5)
      std::cout << " " << row.name << " (Q " << fixed(row.q, 3) << ", e " << fixed(row.eps, 3)
                << ")";
  }
  std::cout << "\n";
}

int write_cases(const Args& args, const grasp::Executor& exec) {
  fs::create_directories(args.figures);
  for (const std::string& name : args.cases) {
    const fs::path file = fs::path(args.dir) / name;
    auto r = plan(file, args, exec);
    if (!r) {
      std::cerr << "q_vs_epsilon: " << name << ": " << r.error().detail << "\n";
      return 1;
    }
    const auto poly = grasp::api::result_polygon(*r);
    grasp::render::RenderOptions o;
    o.width_px = 420;
    o.title = name;
    auto grasp_svg = grasp::render::render_grasp_svg(*r, poly.value_or(grasp::Polygon{}), o);
    o.width_px = 640;
    auto wrench_svg = grasp::render::render_wrench_svg(*r, o);
    if (!grasp_svg || !wrench_svg) {
      std::cerr << "q_vs_epsilon: " << name << ": drawing failed\n";
      return 1;
    }
    const std::string stem = fs::path(name).stem().string();
    std::ofstream(fs::path(args.figures) / (stem + "-grasp.svg")) << *grasp_svg;
    std::ofstream(fs::path(args.figures) / (stem + "-wrench.svg")) << *wrench_svg;
    const Row row = row_of(name, *r);
    std::cout << name << ": Q " << fixed(row.q, 3) << ", form closure "
              << (row.form_closure ? "yes" : "no") << ", epsilon frictionless "
              << fixed(row.eps0, 4) << ", epsilon (mu " << fixed(row.mu, 1) << ") "
              << fixed(row.eps, 4) << ", " << row.contacts << " contacts; wrote " << stem
              << "-grasp.svg, " << stem << "-wrench.svg\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) return 2;
  if (!args.from_csv.empty()) {
    const std::vector<Row> rows = read_csv(args.from_csv);
    if (rows.empty()) {
      std::cerr << "q_vs_epsilon: no rows in " << args.from_csv << "\n";
      return 1;
    }
    report(rows);
    if (!args.plot.empty()) write_plot(rows, args.plot, rows.front().mu);
    return 0;
  }
  if (!fs::is_directory(args.dir)) {
    std::cout << "q_vs_epsilon: " << args.dir << " is absent; nothing to compare\n";
    return 0;
  }
  const grasp::Executor exec = grasp::client::thread_executor(args.threads);
  if (!args.cases.empty()) return write_cases(args, exec);

  std::vector<fs::path> files = grasp::testing::list_silhouettes(args.dir);
  if (args.limit && files.size() > args.limit) files.resize(args.limit);
  std::vector<Row> rows;
  std::size_t errors = 0;
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < files.size(); ++k) {
    auto r = plan(files[k], args, exec);
    if (!r) {
      ++errors;
      std::cerr << "q_vs_epsilon: " << files[k].filename().string() << ": " << r.error().detail
                << "\n";
    } else {
      rows.push_back(row_of(files[k].filename().string(), *r));
    }
    if ((k + 1) % 100 == 0) std::cerr << "q_vs_epsilon: " << k + 1 << " / " << files.size() << "\n";
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::cout << files.size() << " objects in " << fixed(wall, 1) << " s on " << args.threads
            << " threads; fit_mm " << args.fit_mm << "; " << errors << " errors\n";
  if (rows.empty()) return errors ? 1 : 0;
  report(rows);
  if (!args.csv.empty()) write_csv(rows, args.csv);
  if (!args.plot.empty()) write_plot(rows, args.plot, rows.front().mu);
  return errors ? 1 : 0;
}
