#include "io/json_reader.hpp"

#include <fstream>

namespace anpc::io {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw input_error(path, "", "cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw input_error(path, "", std::string("expected JSON: ") + e.what());
  }
}

}  // namespace anpc::io
