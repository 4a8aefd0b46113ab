#include "io/json.hpp"

#include <fmt/format.h>

#include <cmath>

namespace talus {

std::string json_escape(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", c);
    else o += c;
  }
  return o + "\"";
}

void JsonObject::add(const std::string& k, double v) {
  items_.emplace_back(k, std::isfinite(v) ? fmt::format("{:.17g}", v) : "null");
}
void JsonObject::add(const std::string& k, std::int64_t v) { items_.emplace_back(k, std::to_string(v)); }
void JsonObject::add(const std::string& k, bool v) { items_.emplace_back(k, v ? "true" : "false"); }
void JsonObject::add(const std::string& k, const std::string& v) { items_.emplace_back(k, json_escape(v)); }

std::string JsonObject::str() const {
  std::string s = "{\n";
  for (std::size_t i = 0; i < items_.size(); ++i)
    s += fmt::format("  {}: {}{}\n", json_escape(items_[i].first), items_[i].second,
                     i + 1 < items_.size() ? "," : "");
  return s + "}\n";
}

}  // namespace talus
