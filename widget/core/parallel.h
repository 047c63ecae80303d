// A small parallel-for over an index range on std::thread, with cancellation.
#pragma once

#include "core/types.h"

#include <cstdint>
#include <functional>

namespace polyiso {

/// Number of worker threads used by the core (hardware concurrency, at least 1). The
/// environment variable POLYISO_THREADS overrides it.
int workerCount();

/// Calls body(begin, end) on disjoint chunks covering [0, count) from workerCount() threads.
/// Checks `intr` between chunks; reports progress (stage label `stage`) and throws
/// BuildCancelled after all threads stopped if cancellation was requested. Exceptions thrown by
/// `body` are rethrown on the calling thread (the first one wins).
void parallelFor(std::int64_t count, const std::function<void(std::int64_t, std::int64_t)>& body,
                 Interrupter* intr = nullptr, const char* stage = "", std::int64_t grain = 1);

} // namespace polyiso
