#pragma once
// A calibration's measurements TOML (docs/calibration.md): its schema (every key once, io/
// toml_schema.hpp), the file read through core/input_file, and a Reader that checks it and
// reads each key by its declared path, collecting every problem with its line. Private to
// calibrate/: calibrate.cpp reads the rebound and tilt sections through it.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/toml_schema.hpp"

namespace talus {

const Schema& measurements_schema();

/// The file parsed, or an InputError naming its line.
toml::table parse_measurements(const std::string& path);

class MeasurementsReader {
 public:
  explicit MeasurementsReader(std::string file) : file_(std::move(file)) {}
  std::vector<std::string> errors;

  std::string where(const toml::node& n) const { return source_line(n, file_); }
  /// Every key, type and range of the file against its schema.
  void check(const toml::table& root) {
    SchemaChecker ck(file_, measurements_schema());
    ck.walk_table(root);
    errors.insert(errors.end(), ck.errors.begin(), ck.errors.end());
  }
  double number(const toml::table& t, const std::string& path, double def) const {
    return rd_.maybe_number(t, path).value_or(def);
  }
  double number(const toml::table& t, const std::string& path) const { return rd_.number(t, path); }
  std::optional<double> maybe_number(const toml::table& t, const std::string& path) const { return rd_.maybe_number(t, path); }
  std::int64_t integer(const toml::table& t, const std::string& path) const { return rd_.integer(t, path); }
  std::optional<std::int64_t> maybe_integer(const toml::table& t, const std::string& path) const {
    return rd_.maybe_integer(t, path);
  }
  std::string text(const toml::table& t, const std::string& path) const { return rd_.text(t, path); }
  void fail_if_any(const char* what) const {
    if (!errors.empty()) {
      std::vector<std::string> m = errors;
      m.push_back(fmt::format("talus calibrate {}: {} problem(s) in {}; nothing was run or written", what, errors.size(), file_));
      throw InputError(m);
    }
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  SchemaReader rd_{measurements_schema()};
};

}  // namespace talus
