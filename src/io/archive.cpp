#include "io/archive.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <cstring>

#include "core/error.hpp"
#include "core/input_file.hpp"
#include "core/memory.hpp"

namespace talus {
namespace {

constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'C', 'K', 'P'};
constexpr std::uint32_t kFormat = 3;  // 2: the contact lists carry rolling springs; 3: the toe tracker its speed ratios
struct Header {
  char magic[8];
  std::uint32_t format;
  std::uint32_t reserved;
  std::uint64_t payload_bytes;
  std::uint64_t checksum;
};
static_assert(sizeof(Header) == 32);

bool write_all(int fd, const char* p, std::size_t n) {
  while (n) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::uint64_t checksum64(const std::string& data) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const std::size_t words = data.size() / 8;
  for (std::size_t k = 0; k < words; ++k) {
    std::uint64_t w;
    std::memcpy(&w, data.data() + 8 * k, 8);
    h = (h ^ w) * 0x100000001b3ULL;
    h ^= h >> 29;  // the word's high bits reach the low ones, which FNV's multiply alone would not
  }
  for (std::size_t k = 8 * words; k < data.size(); ++k) h = (h ^ static_cast<unsigned char>(data[k])) * 0x100000001b3ULL;
  return h ^ data.size();
}

void write_checkpoint_file(const std::string& path, const std::string& payload) {
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.format = kFormat;
  h.payload_bytes = payload.size();
  h.checksum = checksum64(payload);
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write checkpoint " + tmp + ": " + std::strerror(errno));
  const bool ok = write_all(fd, reinterpret_cast<const char*>(&h), sizeof h) &&
                  write_all(fd, payload.data(), payload.size()) && ::fsync(fd) == 0;
  const int err = errno;
  if (::close(fd) != 0 || !ok) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write checkpoint " + tmp + ": " + std::strerror(ok ? errno : err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename checkpoint " + tmp + ": " + std::strerror(e));
  }
  // The rename itself survives a power cut only once the folder is synced.
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string read_checkpoint_file(const std::string& path) {
  // Through the one input reader: a checkpoint name that is a FIFO, a device or a folder is
  // refused, not waited on; the header is read first, so that a 20 GB sparse file is refused
  // by its first bytes, and a payload larger than the memory left is refused before it is read.
  static constexpr InputFileKind kCheckpoint{"a talus checkpoint", std::uint64_t{1} << 40};
  std::string head;
  try {
    head = read_input_file_head(path, kCheckpoint, sizeof(Header));
  } catch (const InputError& e) {
    throw CheckpointError(e.messages().front().substr(7));  // without "error: ": the caller says what follows
  }
  Header h{};
  if (head.size() < sizeof h) throw CheckpointError(path + ": shorter than a header (truncated)");
  std::memcpy(&h, head.data(), sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw CheckpointError(path + ": not a talus checkpoint");
  if (h.format != kFormat)
    throw CheckpointError(path + ": checkpoint format " + std::to_string(h.format) + ", this talus reads " +
                          std::to_string(kFormat));
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || h.payload_bytes > (std::uint64_t{1} << 40) || size != sizeof h + h.payload_bytes)
    throw CheckpointError(path + ": " + std::to_string(ec ? 0 : size) + " bytes, its header says " +
                          std::to_string(sizeof h + h.payload_bytes) + " (truncated or damaged)");
  if (const auto avail = available_memory_bytes(); avail && static_cast<double>(h.payload_bytes) > *avail)
    throw CheckpointError(path + ": " + std::to_string(h.payload_bytes >> 20) + " MiB, more than the memory left (" +
                          std::to_string(static_cast<std::uint64_t>(*avail) >> 20) + " MiB)");
  std::string payload;
  try {
    payload = read_input_file(path, {"a talus checkpoint", sizeof h + h.payload_bytes});
  } catch (const InputError& e) {
    throw CheckpointError(e.messages().front().substr(7));
  }
  if (payload.size() != sizeof h + h.payload_bytes) throw CheckpointError(path + ": truncated");
  payload.erase(0, sizeof h);  // in place: a checkpoint of gigabytes is not copied
  if (checksum64(payload) != h.checksum) throw CheckpointError(path + ": checksum mismatch (damaged)");
  return payload;
}

}  // namespace talus
