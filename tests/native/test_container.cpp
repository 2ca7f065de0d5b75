#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "io/atomic_file.hpp"
#include "io/container.hpp"
#include "io/crc32.hpp"
#include "test_paths.hpp"

using mp::io::Container;
using mp::io::FormatError;

namespace {

Container sample() {
    Container c("test-kind", 2);
    c.setMeta("note", "hello");
    Eigen::MatrixXf m(3, 4);
    for (int i = 0; i < 12; ++i) m(i / 4, i % 4) = 0.5f * i - 1.f;
    c.putMatrix("m", m);
    c.putVector("v", Eigen::VectorXf::LinSpaced(5, -2.f, 2.f));
    c.putInts("tri", {0, 1, 2, 2, 3, 0}, {2, 3});
    c.putBytes("blob", {1, 2, 3, 250});
    return c;
}

std::string errorOf(const std::vector<uint8_t>& bytes) {
    try {
        Container::parse(bytes.data(), bytes.size());
    } catch (const FormatError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Container, RoundTripsArraysAndMetadata) {
    const auto bytes = sample().serialize();
    const auto c = Container::parse(bytes.data(), bytes.size());
    EXPECT_EQ(c.meta("note"), "hello");
    const auto m = c.matrix("m");
    ASSERT_EQ(m.rows(), 3);
    ASSERT_EQ(m.cols(), 4);
    EXPECT_FLOAT_EQ(m(1, 2), 0.5f * 6 - 1.f);  // row-major order preserved
    EXPECT_FLOAT_EQ(c.vector("v")[4], 2.f);
    EXPECT_EQ(c.ints("tri")[4], 3);
    EXPECT_EQ(c.array("tri").shape, (std::vector<uint64_t>{2, 3}));
    EXPECT_EQ(c.bytes("blob")[3], 250);
    EXPECT_NO_THROW(c.requireKind("test-kind", 2));
}

TEST(Container, ArrayDataIsEightByteAligned) {
    const auto bytes = sample().serialize();
    // Each array's data starts at a multiple of 8 from the file start, so a
    // reader can view f64 data in place; check through the float matrix.
    const float first = -1.f;
    bool found = false;
    for (size_t off = 0; off + 4 <= bytes.size(); off += 8)
        if (std::memcmp(bytes.data() + off, &first, 4) == 0) found = true;
    EXPECT_TRUE(found);
}

TEST(Container, KindAndVersionChecks) {
    const auto c = sample();
    EXPECT_THROW(c.requireKind("mouthpiece-model", 1), FormatError);
    try {
        c.requireKind("test-kind", 1);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos);
    }
    // A version that is no version (the fuzzer's face file with version -1 once loaded).
    for (const char* bad : {"-1", "0", "1.5", "nan", "-inf"}) {
        auto d = sample();
        d.setMeta("kind_version", bad);
        try {
            d.requireKind("test-kind", 2);
            ADD_FAILURE() << bad;
        } catch (const FormatError& e) {
            EXPECT_NE(std::string(e.what()).find("is not a version"), std::string::npos) << e.what();
        }
    }
}

TEST(Container, NamesEachKindOfDamage) {
    const auto good = sample().serialize();
    auto wrongMagic = good;
    wrongMagic[0] = 'X';
    EXPECT_NE(errorOf(wrongMagic).find("magic"), std::string::npos);

    auto truncated = good;
    truncated.resize(good.size() - 10);
    EXPECT_NE(errorOf(truncated).find("truncated"), std::string::npos);

    auto flipped = good;
    flipped[good.size() - 3] ^= 0x10;
    EXPECT_NE(errorOf(flipped).find("checksum"), std::string::npos);

    // A newer format version with a consistent header checksum.
    auto newer = good;
    newer[8] = 2;
    const uint32_t hc = mp::io::crc32(newer.data(), 28);
    std::memcpy(newer.data() + 28, &hc, 4);
    EXPECT_NE(errorOf(newer).find("newer"), std::string::npos);

    EXPECT_NE(errorOf({}).find("magic"), std::string::npos);
}

// Fuzz-style: thousands of random truncations, bit flips and byte overwrites
// of a valid file. Every one must parse cleanly or throw FormatError; run
// under AddressSanitizer (-DMOUTHPIECE_ASAN=ON) this also proves no
// out-of-bounds read.
TEST(Container, FuzzedFilesAreRejectedCleanly) {
    const auto good = sample().serialize();
    std::mt19937 rng(12345);
    int rejected = 0, accepted = 0;
    for (int trial = 0; trial < 6000; ++trial) {
        auto b = good;
        switch (trial % 3) {
            case 0: b.resize(rng() % b.size()); break;
            case 1:
                for (int k = 0, n = 1 + rng() % 4; k < n; ++k) b[rng() % b.size()] ^= uint8_t(1u << (rng() % 8));
                break;
            case 2: b[rng() % b.size()] = uint8_t(rng()); break;
        }
        try {
            Container::parse(b.data(), b.size());
            ++accepted;
        } catch (const FormatError&) {
            ++rejected;
        }
    }
    // Only a byte overwritten with its own value survives; the checksums catch the rest.
    EXPECT_GT(rejected, 5900);
    EXPECT_LT(accepted, 100);
}

// The fuzz above cannot reach the payload parser past the checksums, so also
// fuzz it with checksums recomputed: the parser's own bounds checks must hold.
TEST(Container, FuzzedPayloadsWithValidChecksumsAreRejectedCleanly) {
    const auto good = sample().serialize();
    std::mt19937 rng(777);
    for (int trial = 0; trial < 6000; ++trial) {
        auto b = good;
        for (int k = 0, n = 1 + rng() % 3; k < n; ++k) b[32 + rng() % (b.size() - 32)] = uint8_t(rng());
        if (trial % 2) b.resize(32 + rng() % (b.size() - 32));
        const uint64_t payload = b.size() - 32;
        std::memcpy(b.data() + 16, &payload, 8);
        const uint32_t pc = mp::io::crc32(b.data() + 32, payload);
        std::memcpy(b.data() + 24, &pc, 4);
        const uint32_t hc = mp::io::crc32(b.data(), 28);
        std::memcpy(b.data() + 28, &hc, 4);
        try {
            Container::parse(b.data(), b.size());
        } catch (const FormatError&) {
        }
    }
    SUCCEED();
}

TEST(Container, SaveIsAtomicAndLoadNamesThePath) {
    const auto path = mp::test::tempPath("container.bin");
    sample().save(path);
    EXPECT_EQ(Container::load(path).meta("note"), "hello");
    std::ifstream tmp(path + ".tmp");
    EXPECT_FALSE(tmp.good());
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f << "MPCF";
    }
    try {
        Container::load(path);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
    }
    std::remove(path.c_str());
    EXPECT_THROW(Container::load(path), std::runtime_error);
}
