#include "core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <algorithm>
#include <cstring>

#include "core/error.hpp"

namespace talus {
namespace {

std::string kind_of(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a folder";
  if (S_ISFIFO(st.st_mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  return "not a regular file";
}

std::string mib(std::uint64_t bytes) {
  const double m = static_cast<double>(bytes) / static_cast<double>(kMiB);
  char buf[32];
  std::snprintf(buf, sizeof buf, m >= 10 ? "%.0f MiB" : "%.3g MiB", m);
  return buf;
}

std::string message(const std::string& path, const InputFileKind& kind, const std::string& cited, const std::string& why) {
  // A hostile name is cut for the message: a path of a million characters is not a line to print.
  const std::string p = path.size() > 300 ? path.substr(0, 300) + "..." : path;
  return "error: " + (cited.empty() ? std::string() : cited + ": ") + p + ": " + why + " (expected " + kind.what + ")";
}

// The file's status without opening it (opening a device or FIFO may itself block or act).
std::string status_problem(const std::string& path, const InputFileKind& kind, const std::string& cited, struct stat& st) {
  if (path.empty()) return message(path, kind, cited, "an empty file name");
  if (path.size() >= PATH_MAX) return message(path, kind, cited, "a file name longer than the file system allows");
  if (path.find('\0') != std::string::npos) return message(path, kind, cited, "a file name with a NUL character");
  if (::stat(path.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT) return message(path, kind, cited, "no such file");
    if (e == ENAMETOOLONG) return message(path, kind, cited, "a file name longer than the file system allows");
    return message(path, kind, cited, std::string("cannot be read: ") + std::strerror(e));
  }
  if (!S_ISREG(st.st_mode)) return message(path, kind, cited, kind_of(st) + ", not a regular file");
  if (static_cast<std::uint64_t>(st.st_size) > kind.max_bytes)
    return message(path, kind, cited,
                   mib(static_cast<std::uint64_t>(st.st_size)) + ", larger than the " + mib(kind.max_bytes) + " allowed" +
                       (*kind.hint ? std::string(": ") + kind.hint : std::string()));
  return {};
}

}  // namespace

std::string input_file_problem(const std::string& path, const InputFileKind& kind, const std::string& cited) {
  struct stat st {};
  return status_problem(path, kind, cited, st);
}

namespace {

// The checks, the open, and at most `limit` bytes (the whole file when it is smaller).
std::string read_checked(const std::string& path, const InputFileKind& kind, const std::string& cited, std::uint64_t limit) {
  struct stat st {};
  if (std::string p = status_problem(path, kind, cited, st); !p.empty()) throw InputError(p);
  // O_NONBLOCK: should the name have become a FIFO since the stat, the open does not wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) throw InputError(message(path, kind, cited, std::string("cannot be opened: ") + std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat now {};
  if (::fstat(fd, &now) != 0 || !S_ISREG(now.st_mode))
    throw InputError(message(path, kind, cited, "changed into something that is not a regular file while it was opened"));
  const auto size = static_cast<std::uint64_t>(now.st_size);
  if (size > kind.max_bytes) throw InputError(message(path, kind, cited, "larger than the " + mib(kind.max_bytes) + " allowed"));
  std::string text;
  text.resize(static_cast<std::size_t>(std::min(size, limit)));
  std::size_t got = 0;
  // A file that grows while it is read is read to its size at the open (bounded either way).
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(message(path, kind, cited, std::string("cannot be read: ") + std::strerror(errno)));
    if (n == 0) break;  // shrank since the fstat: what is there
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace

std::string read_input_file(const std::string& path, const InputFileKind& kind, const std::string& cited) {
  return read_checked(path, kind, cited, kind.max_bytes);
}

std::string read_input_file_head(const std::string& path, const InputFileKind& kind, std::size_t n,
                                 const std::string& cited) {
  return read_checked(path, kind, cited, n);
}

}  // namespace talus
