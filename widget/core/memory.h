// Large buffers that are written once: ask the kernel for huge pages before the first touch.
#pragma once

#include <cstddef>
#include <vector>

namespace polyiso {

/// Bytes of a huge page (x86-64 and most arm64 kernels).
constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// Advises the kernel (Linux: madvise MADV_HUGEPAGE) to back the whole 2 MiB pages inside
/// [p, p + bytes) with huge pages when they are first touched; elsewhere, and for ranges without
/// a whole huge page, it does nothing. Only advice: the memory behaves the same either way.
/// Where transparent huge pages are enabled only on request ("madvise", as on our 2-core test
/// machines) this turns 512 page faults into one; on a virtual machine a fault costs microseconds,
/// and writing 100 MB of fresh memory there took 250-370 ms with 4 KiB pages against 50-60 ms
/// with huge pages ("always": the kernel does this anyway; "never": nothing changes).
void adviseHugePages(const void* p, std::size_t bytes);

/// Reserves `n` elements of `v` and advises huge pages for its spare capacity, before the
/// elements are written (resize, insert, push_back).
template <class T>
void reserveHuge(std::vector<T>& v, std::size_t n)
{
    v.reserve(n);
    adviseHugePages(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

} // namespace polyiso
