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

namespace {
// Three million unknown keys are not three million lines worth reading: the first hundred, and
// how many more.
std::vector<std::string> capped(std::vector<std::string> m) {
  constexpr std::size_t kMax = 100;
  if (m.size() > kMax) {
    const std::size_t more = m.size() - kMax;
    m.resize(kMax);
    m.push_back("error: ... and " + std::to_string(more) + " more problems like these (the first " +
                std::to_string(kMax) + " shown)");
  }
  return m;
}
}  // namespace

InputError::InputError(std::vector<std::string> messages)
    : InputError(capped(messages), messages.size()) {}

InputError::InputError(std::vector<std::string> messages, std::size_t count)
    : std::runtime_error(join(messages)), messages_(std::move(messages)), count_(count) {}

}  // namespace talus
