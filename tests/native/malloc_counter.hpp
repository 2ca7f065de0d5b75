#pragma once
// Counting heap allocations for the hot-path tests. Eigen allocates through
// malloc, so malloc_counter.cpp replaces malloc (glibc only) by a counting
// forward to glibc's own entry points; it counts only while armed.
#include <functional>

namespace mp::test {

constexpr bool kCanCountMallocs =
#if defined(__GLIBC__)
    true;
#else
    false;
#endif

// malloc/calloc/realloc calls made while `f` runs.
long mallocsDuring(const std::function<void()>& f);

}  // namespace mp::test
