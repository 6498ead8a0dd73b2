#include "bench_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <stdexcept>

namespace grasp::bench {

Flags& Flags::option(std::string name, std::string help,
                     std::function<void(const std::string&)> set) {
  entries_.push_back({std::move(name), std::move(help), true, std::move(set)});
  return *this;
}

Flags& Flags::option(std::string name, std::string help, double* value) {
  return option(std::move(name), std::move(help), [value](const std::string& t) {
    std::size_t used = 0;
    *value = std::stod(t, &used);
    if (used != t.size()) throw std::invalid_argument(t);
  });
}

Flags& Flags::option(std::string name, std::string help, int* value) {
  return option(std::move(name), std::move(help), [value](const std::string& t) {
    std::size_t used = 0;
    *value = std::stoi(t, &used);
    if (used != t.size()) throw std::invalid_argument(t);
  });
}

Flags& Flags::option(std::string name, std::string help, std::size_t* value) {
  return option(std::move(name), std::move(help), [value](const std::string& t) {
    std::size_t used = 0;
    if (t.empty() || t.front() == '-') throw std::invalid_argument(t);
    *value = std::stoul(t, &used);
    if (used != t.size()) throw std::invalid_argument(t);
  });
}

Flags& Flags::option(std::string name, std::string help, std::string* value) {
  return option(std::move(name), std::move(help), [value](const std::string& t) { *value = t; });
}

Flags& Flags::flag(std::string name, std::string help, bool* on) {
  entries_.push_back(
      {std::move(name), std::move(help), false, [on](const std::string&) { *on = true; }});
  return *this;
}

Flags& Flags::positional(std::string help) {
  positional_help_ = std::move(help);
  return *this;
}

std::string Flags::usage() const {
  std::string out = "usage: " + program_ + " [options]" +
                    (positional_help_.empty() ? "" : " " + positional_help_) + "\n";
  for (const Entry& e : entries_) {
    std::string head = "  " + e.name + (e.takes_value ? " VALUE" : "");
    head.resize(std::max<std::size_t>(head.size() + 2, 26), ' ');
    out += head + e.help + "\n";
  }
  return out;
}

bool Flags::parse(int argc, char** argv, std::vector<std::string>* positional) const {
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "-h" || arg == "--help") {
      std::cerr << usage();
      return false;
    }
    if (!arg.starts_with("--")) {
      if (positional == nullptr) {
        std::cerr << program_ << ": unexpected argument " << arg << "\n" << usage();
        return false;
      }
      positional->push_back(arg);
      continue;
    }
    const auto e = std::find_if(entries_.begin(), entries_.end(),
                                [&](const Entry& x) { return x.name == arg; });
    if (e == entries_.end()) {
      std::cerr << program_ << ": unknown option " << arg << "\n" << usage();
      return false;
    }
    if (e->takes_value && k + 1 >= argc) {
      std::cerr << program_ << ": " << arg << " needs a value\n" << usage();
      return false;
    }
    const std::string value = e->takes_value ? argv[++k] : "";
    try {
      e->set(value);
    } catch (const std::exception&) {
      std::cerr << program_ << ": " << arg << " " << value << ": not a value of " << arg << " ("
                << e->help << ")\n";
      return false;
    }
  }
  return true;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace grasp::bench
