#pragma once
// Independent work on the machine's cores: closed-loop runs, trainings and figures.

#include <cstddef>
#include <functional>

namespace anpc::tool {

/// The machine's hardware threads (at least 1), or the environment's ANPC_THREADS when set.
[[nodiscard]] unsigned worker_count();

/// Runs task(i) once for every i in [0, count) on up to `threads` threads. After every thread has
/// stopped, rethrows the first exception a task threw (the others still ran or were skipped).
void parallel_for(std::size_t count, unsigned threads,
                  const std::function<void(std::size_t)>& task);

}  // namespace anpc::tool
