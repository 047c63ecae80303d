#include "core/memory.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace polyiso {

void adviseHugePages(const void* p, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t lo = (a + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
    const std::uintptr_t hi = (a + bytes) & ~std::uintptr_t(kHugePage - 1);
    if (hi > lo)
        (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE); // advice: a refusal changes nothing
#else
    (void)p;
    (void)bytes;
#endif
}

} // namespace polyiso
