#pragma once
// An output that grows as a run goes (the camera's CSVs): rows appended to NAME.tmp, the file
// renamed to NAME when complete, so that NAME is never a half-written file.
#include <cstdio>
#include <filesystem>
#include <string>

namespace talus {

class StreamFile {
 public:
  /// Opens PATH.tmp and writes the header; throws std::runtime_error if it cannot.
  StreamFile(const std::filesystem::path& path, const std::string& header);
  ~StreamFile();
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;
  void write(const std::string& rows);
  /// Flushes, syncs and renames; false (the .tmp kept) if a write failed or the file was closed.
  bool close();

 private:
  std::filesystem::path path_;
  std::FILE* f_ = nullptr;
  bool failed_ = false;
};

}  // namespace talus
