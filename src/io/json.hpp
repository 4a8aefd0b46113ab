#pragma once
// A flat JSON object writer for summary.json (keys in insertion order).
#include <cstdint>
#include <string>
#include <vector>

namespace talus {

class JsonObject {
 public:
  void add(const std::string& key, double v);
  void add(const std::string& key, std::int64_t v);
  void add(const std::string& key, std::uint64_t v) { add(key, static_cast<std::int64_t>(v)); }
  void add(const std::string& key, bool v);
  void add(const std::string& key, const std::string& v);
  void add(const std::string& key, const char* v) { add(key, std::string(v)); }
  void add_null(const std::string& key) { items_.emplace_back(key, "null"); }
  std::string str() const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

std::string json_escape(const std::string& s);

}  // namespace talus
