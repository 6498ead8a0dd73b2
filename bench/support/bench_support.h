#pragma once
/// What the bench programs share: their command lines (Flags), reading a file whole, fixed-point
/// text and percentiles.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace grasp::bench {

/// A bench program's command line: "--name VALUE" options, "--name" switches, and positional
/// arguments (a folder, say). A value that does not parse, a missing value or an unknown
/// "--name" ends the parse with a message naming it and the program's usage.
class Flags {
 public:
  explicit Flags(std::string program) : program_(std::move(program)) {}
  /// An option: set receives its text and throws (std::invalid_argument, std::out_of_range, as
  /// std::stod and friends do) when it is not a value of the option.
  Flags& option(std::string name, std::string help, std::function<void(const std::string&)> set);
  Flags& option(std::string name, std::string help, double* value);
  Flags& option(std::string name, std::string help, int* value);
  Flags& option(std::string name, std::string help, std::size_t* value);
  Flags& option(std::string name, std::string help, std::string* value);
  Flags& flag(std::string name, std::string help, bool* on);
  /// The positional arguments' meaning, for the usage text.
  Flags& positional(std::string help);

  /// Parses argv[1..argc); false, with the message and the usage on stderr, when it cannot.
  /// -h / --help print the usage and give false too.
  bool parse(int argc, char** argv, std::vector<std::string>* positional = nullptr) const;
  std::string usage() const;

 private:
  struct Entry {
    std::string name, help;
    bool takes_value = true;
    std::function<void(const std::string&)> set;
  };
  std::string program_, positional_help_;
  std::vector<Entry> entries_;
};

/// The file's bytes ("" when it cannot be read).
std::string read_file(const std::filesystem::path& path);
/// v with `decimals` digits after the point.
std::string fixed(double v, int decimals);
/// The p-quantile (0..1) of v, interpolated between neighbours; 0 for no values.
double percentile(std::vector<double> v, double p);

}  // namespace grasp::bench
