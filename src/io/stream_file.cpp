#include "io/stream_file.hpp"

#include <unistd.h>

#include <stdexcept>

namespace talus {

StreamFile::StreamFile(const std::filesystem::path& path, const std::string& header) : path_(path) {
  const std::string tmp = path_.string() + ".tmp";
  f_ = std::fopen(tmp.c_str(), "wb");
  if (!f_) throw std::runtime_error("cannot write " + tmp);
  write(header);
}

StreamFile::~StreamFile() {
  if (f_) std::fclose(f_);
}

void StreamFile::write(const std::string& rows) {
  if (!f_ || rows.empty()) return;
  if (std::fwrite(rows.data(), 1, rows.size(), f_) != rows.size()) failed_ = true;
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
