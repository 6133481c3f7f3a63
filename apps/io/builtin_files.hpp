#pragma once
// The files that come with the tool (configs/: scenarios, study suites, robot files), found from
// the tool's own install wherever it runs from, by name as well as by path.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace anpc::io {

/// The folder of the built-in files: share/anpc/configs beside the running executable's bin/
/// when the tool is installed, else the source tree's configs/ it was built from. Empty when
/// neither exists.
[[nodiscard]] std::filesystem::path builtin_config_dir();

/// The file `text` names: the path itself when it exists as a file; else, for a name (not ending in
/// .yaml or .yml), the built-in file `DIR/FOLDER/TEXT.yaml` ("mujoco/lemniscate" for a scenario, or
/// "robustness" for a suite in FOLDER "suites"). Throws InputError when `text` is a folder or
/// names no file: for a name, naming `what` (the flag or key) and listing the built-in names
/// under FOLDER; for a path, "PATH: cannot read the file".
/// `also` are names the caller resolves itself (the code's built-in scenarios), listed first.
[[nodiscard]] std::filesystem::path builtin_or_file(const std::string& text,
                                                    const std::string& what,
                                                    const std::string& folder,
                                                    const std::vector<std::string>& also = {});

/// The built-in YAML files' names under `folder` of builtin_config_dir(), sorted ("mismatch",
/// "mujoco/lemniscate", ...).
[[nodiscard]] std::vector<std::string> builtin_names(const std::string& folder);

}  // namespace anpc::io
