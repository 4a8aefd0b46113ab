#include "io/archive.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace talus {
namespace {

constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'C', 'K', 'P'};
constexpr std::uint32_t kFormat = 1;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot be read");
  Header h{};
  in.read(reinterpret_cast<char*>(&h), sizeof h);
  if (in.gcount() != static_cast<std::streamsize>(sizeof h)) throw CheckpointError(path + ": shorter than a header (truncated)");
  if (std::memcmp(h.magic, kMagic, 8) != 0) throw CheckpointError(path + ": not a talus checkpoint");
  if (h.format != kFormat)
    throw CheckpointError(path + ": checkpoint format " + std::to_string(h.format) + ", this talus reads " +
                          std::to_string(kFormat));
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size != sizeof h + h.payload_bytes)
    throw CheckpointError(path + ": " + std::to_string(ec ? 0 : size) + " bytes, its header says " +
                          std::to_string(sizeof h + h.payload_bytes) + " (truncated or damaged)");
  std::string payload(h.payload_bytes, '\0');
  in.read(payload.data(), static_cast<std::streamsize>(payload.size()));
  if (in.gcount() != static_cast<std::streamsize>(payload.size())) throw CheckpointError(path + ": truncated");
  if (checksum64(payload) != h.checksum) throw CheckpointError(path + ": checksum mismatch (damaged)");
  return payload;
}

}  // namespace talus
