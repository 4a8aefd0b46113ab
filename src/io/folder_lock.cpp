#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace talus {
namespace {

std::string read_fd(int fd) {
  std::string s(4096, '\0');
  const ssize_t n = ::pread(fd, s.data(), s.size(), 0);
  s.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0')) s.pop_back();
  return s;
}

std::string holder_text(int fd) {
  const std::string s = read_fd(fd);
  return s.empty() ? std::string("another process (it has not yet written who it is)") : s;
}

}  // namespace

std::string lock_holder_line(const std::string& command) {
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", &tm);
  return "pid " + std::to_string(::getpid()) + " on " + host + ": " + command + ", since " + when;
}

std::optional<FolderLock> FolderLock::acquire(const std::filesystem::path& dir, const std::string& who, std::string& why) {
  const std::string file = (dir / kLockFileName).string();
  // O_NOFOLLOW: a lock file that is a link to somewhere else is not followed and written through.
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0644);
  if (fd < 0) {
    why = "cannot make the lock file " + file + ": " + std::strerror(errno);
    return std::nullopt;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    why = file + " is not a regular file: remove it (talus keeps its lock there)";
    ::close(fd);
    return std::nullopt;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    if (e == EWOULDBLOCK) why = holder_text(fd);
    else why = "cannot lock " + file + ": " + std::strerror(e);
    ::close(fd);
    return std::nullopt;
  }
  const std::string line = who + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, line.data(), line.size(), 0);
  }
  return FolderLock(fd);
}

std::optional<std::string> FolderLock::holder(const std::filesystem::path& dir) {
  const std::string file = (dir / kLockFileName).string();
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> out;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) ::flock(fd, LOCK_UN);
  else if (errno == EWOULDBLOCK) out = holder_text(fd);
  ::close(fd);
  return out;
}

FolderLock& FolderLock::operator=(FolderLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor drops the flock
}

}  // namespace talus
