#pragma once
// Every output file is written to a temporary name in the same folder and renamed into place,
// so a reader (or a crash) never sees half a file.
#include <string>

namespace talus {

void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace talus
