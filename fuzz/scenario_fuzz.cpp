// The scenario loader: io::load_scenario, the `controller:` section (tool::controller_spec_from)
// and the resolved scenario as run.json records it.
#include "fuzz_input.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/controller_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  anpc_fuzz::read_input(
      data, size, ".yaml",
      [](const std::string& file) {
        (void)anpc::io::to_json(anpc::io::load_scenario(file)).dump();
      },
      [](const std::string& file) { (void)anpc::tool::controller_spec_from(file); });
  return 0;
}
