// Fuzz targets: the scenario's front door, as `talus check` walks it: TOML text → parse,
// extends, validation, extraction (fuzz_scenario, some 10,000 inputs a second); with
// TALUS_FUZZ_BUILD also → build (insertion behind the memory guard) → the first forces
// (fuzz_scenario_build, a few hundred a second: it fills the scenario's regions). Any
// input must end in InputError (or PhysicsFault for a state that starts unphysical), never a
// crash, a hang or an allocation without bound. With libFuzzer, a structure-aware mutator
// (TALUS_FUZZ_STRUCTURED) also replaces values of well-formed files by extremes, since most
// crashes found by hand came from well-formed files with extreme values, and puts names of
// files that are no regular files (tests/fuzz/hostile_files.hpp) into string fields.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "hostile_files.hpp"
#include "scenario/build.hpp"
#include "scenario/load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A run's memory is guarded against the machine's; a fuzz campaign against a small cap.
  setenv("TALUS_MEMORY_LIMIT_BYTES", "300000000", 0);
  (void)talus_fuzz::hostile_file_names();  // the FIFO, folder and sparse file the corpus names
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    talus::Scenario sc = talus::load_scenario_string(text, "fuzz.toml");
#ifdef TALUS_FUZZ_BUILD
    talus::BuiltRun built = talus::build_simulation(sc);
    if (built.sim->particles().size() <= 20000) built.sim->step(1);
#endif
  } catch (const talus::InputError&) {
  } catch (const talus::PhysicsFault&) {
  }
  return 0;
}

#ifdef TALUS_FUZZ_STRUCTURED
#include <toml++/toml.h>

#include <random>
#include <sstream>
#include <vector>

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace {
// Every value node of a table, depth first.
void collect(toml::node& n, std::vector<toml::node*>& out) {
  if (auto* t = n.as_table())
    for (auto&& [k, v] : *t) collect(v, out);
  else if (auto* a = n.as_array())
    for (auto& v : *a) collect(v, out);
  out.push_back(&n);
}
}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int seed) {
  std::mt19937_64 rng(seed);
  // One mutation in eight: parsing and writing the file back costs far more than a byte
  // mutation, which keeps exploring the parser itself.
  if (rng() % 8 != 0) return LLVMFuzzerMutate(data, size, max_size);
  toml::table root;
  try {
    root = toml::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const toml::parse_error&) {
    return LLVMFuzzerMutate(data, size, max_size);
  }
  std::vector<toml::node*> nodes;
  collect(root, nodes);
  nodes.pop_back();  // the root itself
  if (nodes.empty()) return LLVMFuzzerMutate(data, size, max_size);
  toml::node& n = *nodes[rng() % nodes.size()];
  static const double kReals[] = {0.0, -1.0, 9007199254740993.0, 9.223372036854775807e18, 1e308, 1e-308,
                                  -1e308, 5e-324, std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()};
  static const std::int64_t kInts[] = {0, -1, 9007199254740993LL, std::numeric_limits<std::int64_t>::max(),
                                       std::numeric_limits<std::int64_t>::min(), 100000000, 4294967296LL};
  auto replace = [&](auto&& v) {
    if (auto* t = n.as_table()) { t->clear(); t->insert("x", v); }
    else if (auto* a = n.as_array()) { a->clear(); for (int k = 0; k < 3; ++k) a->push_back(v); }
    else if (auto* f = n.as_floating_point()) { if constexpr (std::is_same_v<std::decay_t<decltype(v)>, double>) *f = v; }
    else if (auto* i = n.as_integer()) { if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::int64_t>) *i = v; }
    else if (auto* s = n.as_string()) {  // a long word, or a file name no reader may open
      const auto& names = talus_fuzz::hostile_file_names();
      *s = rng() % 2 ? std::string(1 + rng() % 5000, 'a') : names[rng() % names.size()];
    }
    else if (auto* b = n.as_boolean()) { *b = !b->get(); }
  };
  switch (rng() % 4) {
    case 0: replace(kReals[rng() % std::size(kReals)]); break;
    case 1: replace(kInts[rng() % std::size(kInts)]); break;
    case 2:
      if (auto* a = n.as_array()) {  // a huge array
        const std::size_t k = 1 + rng() % 10000;  // within -max_len once written
        for (std::size_t q = 0; q < k; ++q) a->push_back(1.0);
      } else if (auto* f = n.as_floating_point()) {
        *f = kReals[rng() % std::size(kReals)];
      } else if (auto* i = n.as_integer()) {
        *i = kInts[rng() % std::size(kInts)];
      }
      break;
    default: replace(kReals[rng() % std::size(kReals)]);
  }
  std::ostringstream os;
  os << root;
  const std::string out = os.str();
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::copy(out.begin(), out.end(), data);
  return out.size();
}
#endif
