#pragma once
// Counting heap allocations for the hot-path tests. Eigen allocates through
// malloc, so malloc_counter.cpp replaces malloc (glibc only) by a counting
// forward to glibc's own entry points; it counts only while armed. Not under
// AddressSanitizer, whose allocator owns malloc (freeing its blocks through
// glibc aborts).
#include <functional>

#if defined(__SANITIZE_ADDRESS__)
#define MP_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MP_UNDER_ASAN 1
#endif
#endif

#if defined(__GLIBC__) && !defined(MP_UNDER_ASAN)
#define MP_COUNT_MALLOCS 1
#endif

namespace mp::test {

constexpr bool kCanCountMallocs =
#if defined(MP_COUNT_MALLOCS)
    true;
#else
    false;
#endif

// malloc/calloc/realloc calls made while `f` runs.
long mallocsDuring(const std::function<void()>& f);

}  // namespace mp::test
