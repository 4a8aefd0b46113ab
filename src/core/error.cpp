#include "core/error.hpp"

namespace talus {
namespace {
std::string join(const std::vector<std::string>& m) {
  std::string s;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (i) s += '\n';
    s += m[i];
  }
  return s;
}
}  // namespace

InputError::InputError(std::vector<std::string> messages)
    : std::runtime_error(join(messages)), messages_(std::move(messages)) {}

}  // namespace talus
