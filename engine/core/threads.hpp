// SPDX-License-Identifier: MIT
#pragma once
/// @file The number of worker threads this process's tasks run on.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>

namespace engine {

/// The arena's concurrency capped by the global limit (`--threads N` sets one): the arena alone
/// reports every core even when the limit lets only N threads work.
inline int worker_threads() {
  const auto limit = oneapi::tbb::global_control::active_value(oneapi::tbb::global_control::max_allowed_parallelism);
  return std::max(1, std::min(oneapi::tbb::this_task_arena::max_concurrency(), static_cast<int>(limit)));
}

}  // namespace engine
