// Fuzz target: the study file (study/plan.cpp): parse, check, expand the matrix and sweeps,
// read measured profiles and load every run's scenario (a study without `base` uses the
// built-in base case). plan_study reads a file, so the input is written to one first.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "hostile_files.hpp"
#include "study/plan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/talus_fuzz_study_XXXXXX";
    const char* d = mkdtemp(tmpl);
    return std::string(d ? d : "/tmp");
  }();
  (void)talus_fuzz::hostile_file_names();  // the FIFO, folder and sparse file the corpus names
  const std::string path = dir + "/study.toml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)talus::plan_study(path);
  } catch (const talus::InputError&) {
  }
  return 0;
}
