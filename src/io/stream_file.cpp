#include "io/stream_file.hpp"

#include <unistd.h>

#include <stdexcept>
#include <string>

namespace talus {

StreamFile::StreamFile(const std::filesystem::path& path, const std::string& header) : path_(path) {
  const std::string tmp = path_.string() + ".tmp";
  f_ = std::fopen(tmp.c_str(), "wb");
  if (!f_) throw std::runtime_error("cannot write " + tmp);
  write(header);
}

StreamFile::StreamFile(const std::filesystem::path& path, std::uint64_t bytes) : path_(path), bytes_(bytes) {
  namespace fs = std::filesystem;
  const std::string tmp = path_.string() + ".tmp";
  std::error_code ec;
  if (!fs::exists(tmp, ec) && fs::exists(path_, ec)) fs::rename(path_, tmp, ec);
  const auto size = fs::file_size(tmp, ec);
  if (ec) throw std::runtime_error("cannot continue " + tmp + ": " + ec.message());
  if (size < bytes)
    throw std::runtime_error("cannot continue " + tmp + ": " + std::to_string(size) + " bytes, the checkpoint had " +
                             std::to_string(bytes));
  fs::resize_file(tmp, bytes, ec);
  if (ec) throw std::runtime_error("cannot continue " + tmp + ": " + ec.message());
  f_ = std::fopen(tmp.c_str(), "ab");
  if (!f_) throw std::runtime_error("cannot continue " + tmp);
}

bool StreamFile::sync() {
  if (!f_) return false;
  failed_ = std::fflush(f_) != 0 || failed_;
  failed_ = fsync(fileno(f_)) != 0 || failed_;
  return !failed_;
}

StreamFile::~StreamFile() {
  if (f_) std::fclose(f_);
}

void StreamFile::write(const std::string& rows) {
  if (!f_ || rows.empty()) return;
  if (std::fwrite(rows.data(), 1, rows.size(), f_) != rows.size()) failed_ = true;
  bytes_ += rows.size();
}

bool StreamFile::close() {
  if (!f_) return false;
  failed_ = std::fflush(f_) != 0 || failed_;
  failed_ = fsync(fileno(f_)) != 0 || failed_;
  failed_ = std::fclose(f_) != 0 || failed_;
  f_ = nullptr;
  const std::string tmp = path_.string() + ".tmp";
  return !failed_ && std::rename(tmp.c_str(), path_.c_str()) == 0;
}

}  // namespace talus
