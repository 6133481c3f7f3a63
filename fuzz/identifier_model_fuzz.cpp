// The identifier's model file (io/model_json): read, checked and written back.
#include "fuzz_input.hpp"
#include "io/model_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  anpc_fuzz::read_input(data, size, ".json", [](const std::string& file) {
    (void)anpc::io::model_to_json(anpc::io::load_model(file)).dump();
  });
  return 0;
}
