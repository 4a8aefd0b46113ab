#pragma once
// Names of files that are not regular files of sane size, for the fuzzers' string fields
// (particles.csv, meshes[].file, a multisphere template, a study's base and profiles): a
// device, a FIFO, a folder, a 20 GB sparse file, a link to a device, a name longer than the
// file system allows, an empty name. Every reader must refuse each at once (core/input_file.hpp);
// a reader that opened one would hang the campaign (libFuzzer's -timeout) or the replay.
// The files are made once per process, under /tmp/talus_fuzz_files, so that committed corpus
// inputs that name them mean the same thing on every machine.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>
#include <vector>

namespace talus_fuzz {

inline const std::vector<std::string>& hostile_file_names() {
  static const std::vector<std::string> names = [] {
    const std::string d = "/tmp/talus_fuzz_files";
    ::mkdir(d.c_str(), 0755);
    ::mkfifo((d + "/fifo").c_str(), 0644);
    ::mkdir((d + "/folder").c_str(), 0755);
    if (const int fd = ::open((d + "/sparse").c_str(), O_WRONLY | O_CREAT, 0644); fd >= 0) {
      [[maybe_unused]] const int r = ::ftruncate(fd, off_t{20} << 30);  // no blocks written
      ::close(fd);
    }
    [[maybe_unused]] const int r = ::symlink("/dev/zero", (d + "/link").c_str());
    return std::vector<std::string>{"/dev/zero", "/dev/stdin", "/dev/tty", d + "/fifo", d + "/folder", d + "/sparse",
                                    d + "/link", "/", "", std::string(5000, 'n'), d + "/" + std::string(300, 'n')};
  }();
  return names;
}

}  // namespace talus_fuzz
