#pragma once
// Numbers in messages as a person writes them.

#include <string>

namespace anpc {

/// The shortest text that reads back as `v`, with the exponent as a person writes it (1e6,
/// 1e-12, not 1e+06); "inf" and "-inf" for the infinities.
[[nodiscard]] std::string number_text(double v);

}  // namespace anpc
