#pragma once
// The three error channels (STYLE.md): input errors (exit code 2, collected and reported
// together), run-time physics faults (exit code 3, with step/particle/advice), and programmer
// errors (assertions).
#include <stdexcept>
#include <string>
#include <vector>

namespace talus {

/// Everything wrong with a user's input, each message already formatted as
/// "file:line: key = value — what is allowed"; beyond 100, the rest counted in one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<std::string> messages);
  explicit InputError(const std::string& message) : InputError(std::vector<std::string>{message}) {}
  const std::vector<std::string>& messages() const { return messages_; }
  /// How many problems there were (messages() holds at most 100 of them and a line more).
  std::size_t count() const { return count_; }

 private:
  InputError(std::vector<std::string> messages, std::size_t count);
  std::vector<std::string> messages_;
  std::size_t count_ = 0;
};

/// The simulation became unphysical (NaN, overlap deeper than the time step can resolve).
class PhysicsFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kExitInputError = 2;
inline constexpr int kExitPhysicsFault = 3;
inline constexpr int kExitRuntimeError = 4;  ///< neither input nor physics: out of memory, a full disk, ...
inline constexpr int kExitInterrupted = 130;  ///< 128 + SIGINT, as shells report it

}  // namespace talus
