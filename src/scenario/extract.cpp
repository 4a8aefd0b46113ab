#include "scenario/extract.hpp"

#include "scenario/extract_sections.hpp"

namespace talus {

Scenario extract(toml::table& root, const std::string& file, std::vector<std::string>& errors, const Checker& ck) {
  extract_detail::Extract x(root, file, errors, ck);
  x.time_run_physics();
  x.flume();
  x.domain_and_limits();  // after the flume, whose box is the default domain
  x.materials();
  x.pairs();
  x.walls();
  x.meshes();
  x.analysis();  // after the domain and the meshes: a flow line spans the one, a terrain is one of the others
  x.camera();
  x.particles();
  x.clumps();
  x.inserts();
  return std::move(x.s);
}

}  // namespace talus
