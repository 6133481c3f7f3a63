#include "io/builtin_files.hpp"

#include <algorithm>
#include <system_error>

#include "io/error.hpp"

// Set by apps/CMakeLists.txt; empty in builds of the readers alone (the fuzzers).
#ifndef ANPC_SOURCE_CONFIG_DIR
#define ANPC_SOURCE_CONFIG_DIR ""
#endif
#ifndef ANPC_INSTALL_DATA_SUBDIR
#define ANPC_INSTALL_DATA_SUBDIR "share/anpc/configs"
#endif

namespace anpc::io {

namespace {
namespace fs = std::filesystem;

fs::path running_executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

bool is_folder(const fs::path& p) {
  std::error_code ec;
  return !p.empty() && fs::is_directory(p, ec);
}
}  // namespace

fs::path builtin_config_dir() {
  const fs::path exe = running_executable();
  if (!exe.empty()) {
    const fs::path installed = exe.parent_path().parent_path() / ANPC_INSTALL_DATA_SUBDIR;
    if (is_folder(installed)) return installed;
  }
  const fs::path source(ANPC_SOURCE_CONFIG_DIR);
  if (is_folder(source)) return source;
  return {};
}

std::vector<std::string> builtin_names(const std::string& folder) {
  std::vector<std::string> names;
  const fs::path dir = builtin_config_dir();
  if (dir.empty()) return names;
  const fs::path root = folder.empty() ? dir : dir / folder;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->path().extension() != ".yaml" || !it->is_regular_file(ec)) continue;
    // A suite is not a scenario: the scenarios' list leaves the suites' folder out.
    const fs::path relative = fs::relative(it->path(), root, ec);
    if (folder.empty() && *relative.begin() == "suites") continue;
    names.push_back((relative.parent_path() / relative.stem()).generic_string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

fs::path builtin_or_file(const std::string& text, const std::string& what,
                         const std::string& folder, const std::vector<std::string>& also) {
  std::error_code ec;
  const fs::path given(text);
  if (fs::is_regular_file(given, ec)) return given;
  if (fs::is_directory(given, ec)) {
    throw input_error(what + " " + text, "",
                      "is a folder; expected a YAML file or a built-in name");
  }
  // A path the user typed as one (a YAML file's name, an absolute path) is not a name to look up.
  if (given.extension() == ".yaml" || given.extension() == ".yml" || given.is_absolute()) {
    throw input_error(text, "", "cannot read the file");
  }
  const fs::path dir = builtin_config_dir();
  if (!dir.empty() && !text.empty()) {
    fs::path builtin = (folder.empty() ? dir : dir / folder) / given;
    builtin += ".yaml";
    if (fs::is_regular_file(builtin, ec)) return builtin;
  }
  std::string names;
  std::vector<std::string> all = also;
  for (const std::string& n : builtin_names(folder)) {
    if (std::find(all.begin(), all.end(), n) == all.end()) all.push_back(n);
  }
  for (const std::string& n : all) names += (names.empty() ? "" : ", ") + n;
  throw input_error(what + " " + text, "",
                    "no such file, and not a built-in name (" +
                        (names.empty() ? std::string("none found") : names) + ")");
}

}  // namespace anpc::io
