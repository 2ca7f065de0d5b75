#include "malloc_counter.hpp"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<bool> gArmed{false};
std::atomic<long> gMallocs{0};
#if defined(MP_COUNT_MALLOCS)
void count() {
    if (gArmed.load(std::memory_order_relaxed)) gMallocs.fetch_add(1, std::memory_order_relaxed);
}
#endif
}  // namespace

#if defined(MP_COUNT_MALLOCS)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
    count();
    return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
    count();
    return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
    count();
    return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace mp::test {

long mallocsDuring(const std::function<void()>& f) {
    gMallocs = 0;
    gArmed = true;
    f();
    gArmed = false;
    return gMallocs;
}

}  // namespace mp::test
