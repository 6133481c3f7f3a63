// The feedforward's model file (io/feedforward_json): read, checked and written back.
#include "fuzz_input.hpp"
#include "io/feedforward_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  anpc_fuzz::read_input(data, size, ".json", [](const std::string& file) {
    (void)anpc::io::feedforward_to_json(anpc::io::load_feedforward(file)).dump();
  });
  return 0;
}
