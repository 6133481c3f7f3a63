#!/usr/bin/env bash
# Every public header compiles on its own includes: each of include/anpc/**/*.hpp alone in a
# translation unit, syntax only, on every core. A header that leans on what its includer happened
# to include first fails here, whatever the unity build of the library hides.
# Usage: scripts/check-headers.sh CXX INCLUDE_DIR...
set -euo pipefail
cd "$(dirname "$0")/.."
cxx=$1
shift
flags=(-std=c++20 -fsyntax-only -Wall -Wextra -Werror -Iinclude)
for dir in "$@"; do flags+=(-isystem "$dir"); done
export cxx
export flags_text="${flags[*]}"
failed=$(find include/anpc -name '*.hpp' | sort | xargs -P "$(nproc)" -I{} bash -c \
  'echo "#include \"${1#include/}\"" | $cxx $flags_text -x c++ - -o /dev/null 2>/dev/null || echo "$1"' _ {})
count=$(find include/anpc -name '*.hpp' | wc -l)
if [ -n "$failed" ]; then
  echo "headers that do not compile alone:"
  echo "$failed"
  exit 1
fi
echo "$count headers compile alone"
