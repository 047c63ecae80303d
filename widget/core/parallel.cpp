#include "core/parallel.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace polyiso {

int workerCount()
{
    if (const char* env = std::getenv("POLYISO_THREADS")) {
        const int n = std::atoi(env);
        if (n > 0)
            return std::min(n, 256);
    }
    const unsigned hc = std::thread::hardware_concurrency();
    return hc == 0 ? 1 : int(std::min(hc, 256u));
}

void parallelFor(std::int64_t count, const std::function<void(std::int64_t, std::int64_t)>& body,
                 Interrupter* intr, const char* stage, std::int64_t grain)
{
    if (count <= 0)
        return;
    grain = std::max<std::int64_t>(grain, 1);
    const int threads = int(std::min<std::int64_t>(workerCount(), (count + grain - 1) / grain));
    // Chunks small enough for load balance and frequent cancellation checks.
    const std::int64_t chunk = std::max<std::int64_t>(grain, count / (std::int64_t(threads) * 16 + 1));
    std::atomic<std::int64_t> next{0};
    std::atomic<std::int64_t> done{0};
    std::atomic<bool> stop{false};
    std::exception_ptr error;
    std::mutex errorMutex;

    auto worker = [&](bool reporter) {
        for (;;) {
            if (stop.load())
                return;
            if (intr && intr->cancelled()) {
                stop.store(true);
                return;
            }
            const std::int64_t b = next.fetch_add(chunk);
            if (b >= count)
                return;
            const std::int64_t e = std::min(count, b + chunk);
            try {
                body(b, e);
            } catch (...) {
                std::lock_guard<std::mutex> lock(errorMutex);
                if (!error)
                    error = std::current_exception();
                stop.store(true);
                return;
            }
            const std::int64_t d = done.fetch_add(e - b) + (e - b);
            if (reporter && intr)
                intr->progress(stage, double(d) / double(count));
        }
    };

    std::vector<std::thread> pool;
    pool.reserve(std::size_t(threads > 0 ? threads - 1 : 0));
    for (int i = 1; i < threads; ++i)
        pool.emplace_back(worker, false);
    worker(true);
    for (auto& t : pool)
        t.join();
    if (error)
        std::rethrow_exception(error);
    if (intr && intr->cancelled())
        throw BuildCancelled();
    if (intr)
        intr->progress(stage, 1.0);
}

} // namespace polyiso
