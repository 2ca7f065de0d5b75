// libFuzzer target (clang -fsanitize=fuzzer,address,undefined; build/asan):
// inputs are container files; the custom mutator parses one and applies the
// structured mutations of tools/fuzz/mutator.cpp, so every input it makes
// has valid checksums and reaches the loaders, coverage-guided. Run:
//   build/asan/tools/fuzz/mp_fuzz_libfuzzer -max_len=4000000 -timeout=10 \
//       -rss_limit_mb=3072 -runs=N CORPUS_DIR   (CORPUS_DIR holding models/grid-s1.mpm)
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "exercise.hpp"
#include "io/container.hpp"
#include "mutator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const mp::fuzz::Outcome o = mp::fuzz::exercise(data, size);
    if (o.kind == mp::fuzz::Outcome::SilentNaN || o.kind == mp::fuzz::Outcome::OutOfMemory) {
        std::fprintf(stderr, "mp_fuzz_libfuzzer: %s: %s\n", mp::fuzz::kindName(o.kind), o.message.c_str());
        std::abort();
    }
    if ((o.kind == mp::fuzz::Outcome::Refused || o.kind == mp::fuzz::Outcome::RuntimeError) && o.message.empty()) {
        std::fprintf(stderr, "mp_fuzz_libfuzzer: refused without a message\n");
        std::abort();
    }
    return 0;
}

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned int seed) {
    mp::io::Container c;
    try {
        c = mp::io::Container::parse(data, size);
    } catch (const std::exception&) {
        // Not a container (libFuzzer's own starting input): raw byte mutation.
        return LLVMFuzzerMutate(data, size, maxSize);
    }
    mp::Rng rng(seed);
    try {
        mp::fuzz::mutate(c, rng);
    } catch (const std::exception&) {
        return size;
    }
    const std::vector<uint8_t> out = c.serialize();
    if (out.size() > maxSize) return size;
    std::memcpy(data, out.data(), out.size());
    return out.size();
}
