#pragma once
// Numbers in messages as a person writes them (the library's, anpc/core/number_text.hpp).

#include "anpc/core/number_text.hpp"

namespace anpc::io {

using anpc::number_text;

}  // namespace anpc::io
