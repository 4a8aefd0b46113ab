#pragma once
// One writer per folder: a run folder (or a study's) is written by the process that holds its
// lock, an exclusive flock(2) on DIR/.talus.lock. The kernel drops the lock when the process
// ends, however it ends (SIGKILL included), so a killed run never blocks its own resume, and
// nothing has to be cleaned up. The file says who holds it, for the message that refuses a
// second writer.
#include <filesystem>
#include <optional>
#include <string>

namespace talus {

inline constexpr const char* kLockFileName = ".talus.lock";

class FolderLock {
 public:
  /// The lock of `dir` (which must exist), taken for this object's life; `who` is written into
  /// the lock file (a line: pid, host, command, start time). When another process holds it,
  /// nullopt, and `why` says who ("pid 1234 on host: talus run ... since ..."); when the lock
  /// file cannot be made (a read-only folder), nullopt and the reason.
  static std::optional<FolderLock> acquire(const std::filesystem::path& dir, const std::string& who, std::string& why);

  /// Who holds the lock of `dir` now, or nullopt when nobody does (no lock file, or the lock
  /// free: taken and dropped at once).
  static std::optional<std::string> holder(const std::filesystem::path& dir);

  FolderLock(FolderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  FolderLock& operator=(FolderLock&& o) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

 private:
  explicit FolderLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

/// "pid N on HOST: ARGS..., since YYYY-MM-DD HH:MM:SS": what a lock file says of its holder.
std::string lock_holder_line(const std::string& command);

}  // namespace talus
