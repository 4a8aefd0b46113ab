// The fuzz targets without libFuzzer: every file under the folders given is fed to the
// target once (the committed corpus, replayed by ctest, under the sanitizers in CI). An input
// that crashes fails the test; one that takes longer than TALUS_REPLAY_MAX_S (default 10 s)
// is reported as a hang.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const char* env = std::getenv("TALUS_REPLAY_MAX_S");
  const double max_s = env ? std::atof(env) : 10.0;
  std::vector<fs::path> files;
  for (int a = 1; a < argc; ++a) {
    if (fs::is_directory(argv[a])) {
      for (const auto& e : fs::recursive_directory_iterator(argv[a]))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.emplace_back(argv[a]);
    }
  }
  std::sort(files.begin(), files.end());
  int slow = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const auto t0 = std::chrono::steady_clock::now();
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s > max_s) {
      std::fprintf(stderr, "hang: %s took %.1f s\n", f.c_str(), s);
      ++slow;
    }
  }
  std::printf("%zu inputs replayed, %d over %.0f s\n", files.size(), slow, max_s);
  return files.empty() || slow ? 1 : 0;
}
