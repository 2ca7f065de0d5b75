// Files from strangers: the checked-reading helpers (io/checked.hpp), bounded
// reads, exclusive temporary files, and the shipped model edited the way the
// fuzzers edit it -- every edit refused with a message naming the field, or
// loaded and used without a non-finite output. The hostile files of issue 15
// themselves are made by tools/fuzz/hostile.mjs and checked in
// tests/js/hostile.test.mjs (natively, under ASan when built, and in WASM).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

#include "aam/warp.hpp"
#include "exercise.hpp"
#include "io/atomic_file.hpp"
#include "io/checked.hpp"
#include "io/container.hpp"
#include "mutator.hpp"
#include "synth/model.hpp"
#include "test_paths.hpp"

namespace mp {
namespace {

std::string shipped() { return std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm"; }

template <class F>
std::string refusal(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(accepted)";
}

TEST(Checked, MetadataRangesAndWholeNumbers) {
    io::Container c("t");
    c.setMeta("p/n", "7");
    c.setMeta("p/big", "2147483647");
    c.setMeta("p/frac", "2.5");
    c.setMeta("p/nan", "nan");
    c.setMeta("p/junk", "12abc");
    const io::Fields f(c, "p/");
    EXPECT_EQ(f.integer("n", 1, 10), 7);
    EXPECT_EQ(refusal([&] { f.integer("big", 1, 32); }), "'p/big' is 2147483647, outside 1..32");
    EXPECT_EQ(refusal([&] { f.integer("frac", 0, 9); }), "'p/frac' is 2.5: it must be a whole number");
    EXPECT_EQ(refusal([&] { f.real("nan", 0, 1); }), "'p/nan' is nan: it must be finite");
    EXPECT_EQ(refusal([&] { f.real("junk", 0, 1); }), "'p/junk' is not a number: '12abc'");
    EXPECT_EQ(refusal([&] { f.real("absent", 0, 1); }), "missing metadata 'p/absent'");
    EXPECT_EQ(refusal([&] { f.flag("n"); }), "'p/n' is 7, outside 0..1");
}

TEST(Checked, ArraysAreCheckedBeforeUse) {
    io::Container c("t");
    c.putMatrix("m", Eigen::MatrixXf::Ones(3, 4));
    Eigen::VectorXf v = Eigen::VectorXf::Ones(5);
    v[2] = std::numeric_limits<float>::quiet_NaN();
    c.putVector("v", v);
    c.putInts("tri", {0, 1, 2, 2, 1, 9}, {2, 3});
    const io::Fields f(c);
    EXPECT_EQ(f.matrix("m", io::Extent::exactly(3), io::Extent::upTo(4)).cols(), 4);
    EXPECT_EQ(refusal([&] { f.matrix("m", io::Extent::exactly(2, "the support points"), io::Extent::any()); }),
              "'m' has 3 rows, expected 2 (the support points)");
    EXPECT_EQ(refusal([&] { f.matrix("m", io::Extent::any(), io::Extent::upTo(2)); }), "'m' has 4 columns, expected at most 2");
    EXPECT_EQ(refusal([&] { f.vector("m", io::Extent::any()); }), "'m' is 3 x 4: expected a 1-D array");
    EXPECT_EQ(refusal([&] { f.vector("v", io::Extent::any()); }), "'v' element 2 is nan: every value must be finite");
    EXPECT_EQ(refusal([&] { f.ints("tri", io::Extent::any(), {3}, 0, 5); }), "'tri' element 5 is 9, outside 0..5");
    EXPECT_EQ(refusal([&] { f.ints("tri", io::Extent::any(), {2}, 0, 9); }), "'tri' has 3 columns, expected 2");
    EXPECT_EQ(refusal([&] { f.ints("m", io::Extent::any(), {4}, 0, 9); }), "'m' has dtype f32, expected i32");
}

TEST(Checked, SizeArithmeticRefusesOverflow) {
    EXPECT_EQ(io::checkedMul(1 << 20, 1 << 10, "x"), int64_t(1) << 30);
    EXPECT_NE(refusal([] { io::checkedMul(int64_t(1) << 40, int64_t(1) << 30, "raster"); }).find("raster"),
              std::string::npos);
    EXPECT_NE(refusal([] { io::checkedMul(65999998, 72, "texture", int64_t(1) << 22); }).find("too large"),
              std::string::npos);
    EXPECT_NE(refusal([] { io::checkedAdd(std::numeric_limits<int64_t>::max(), 1, "sum"); }).find("too large"),
              std::string::npos);
}

TEST(Hostile, ReadsAreBounded) {
    // /dev/zero is refused from its first 32 bytes; a long file past the limit.
    EXPECT_EQ(refusal([] { io::Container::load("/dev/zero"); }), "/dev/zero: not a mouthpiece file (wrong magic bytes)");
    const std::string path = test::tempPath("long.bin");
    io::writeFileAtomic(path, std::string(1000, 'x'));
    EXPECT_EQ(io::readFile(path, 1000).size(), 1000u);
    EXPECT_NE(refusal([&] { io::readFile(path, 999); }).find("longer than the 999 bytes allowed"), std::string::npos);
    EXPECT_EQ(io::readFilePrefix(path, 32).size(), 32u);
    // A header declaring more than a loader reads is refused before the payload is read.
    io::Container c("t");
    c.putBytes("b", std::vector<uint8_t>(4096, 1));
    c.save(path);
    EXPECT_NE(refusal([&] { io::readContainerFile(path, 1024); }).find("more than the"), std::string::npos);
    std::remove(path.c_str());
}

TEST(Hostile, TemporaryFilesAreExclusiveAndUnpredictable) {
    // The old name (OUT.tmp.<pid>) planted as a symlink to a victim: neither is written through.
    const std::string out = test::tempPath("atomic-out.csv"), victim = test::tempPath("victim.txt");
    io::writeFileAtomic(victim, std::string("precious"));
    const std::string planted = out + ".tmp." + std::to_string(getpid());
    std::remove(planted.c_str());
    ASSERT_EQ(symlink(victim.c_str(), planted.c_str()), 0);
    io::writeFileAtomic(out, std::string("new contents"));
    std::ifstream v(victim), o(out);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(v), {}), "precious");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(o), {}), "new contents");
    struct stat st{};
    EXPECT_EQ(lstat(planted.c_str(), &st), 0);  // the plant is left alone
    EXPECT_TRUE(S_ISLNK(st.st_mode));
    for (const auto& p : {out, victim, planted}) std::remove(p.c_str());
}

TEST(Hostile, WarpRefusesOutOfRangeTrianglesAndHugeWork) {
    const Eigen::VectorXf shape = (Eigen::VectorXf(6) << 0, 0, 10, 0, 0, 10).finished();
    EXPECT_NE(refusal([&] { aam::PiecewiseAffineWarp(shape, {{0, 1, 1 << 30}}, 16, 16); }).find("outside the shape"),
              std::string::npos);
    EXPECT_NE(refusal([&] { aam::PiecewiseAffineWarp(shape, {{0, 1, 2}}, 65999998, 72); }).find("larger than"),
              std::string::npos);
    const Eigen::VectorXf wide = (Eigen::VectorXf(6) << -1e30f, -1e30f, 1e30f, -1e30f, 0, 1e30f).finished();
    std::vector<aam::Triangle> many(64, aam::Triangle{0, 1, 2});
    EXPECT_NE(refusal([&] { aam::PiecewiseAffineWarp(wide, many, 4096, 4096); }).find("bounding boxes"),
              std::string::npos);
    // Huge but finite: clamped, no UB (the sanitizer build checks); refused as covering no pixel.
    EXPECT_NE(refusal([&] { aam::PiecewiseAffineWarp(wide, {{0, 1, 2}}, 64, 64); }).find("covers no texture pixel"),
              std::string::npos);
}

// The shipped model through the fuzzer's own mutations: a few hundred here
// (the campaigns run far more, tools/fuzz/README.md); none may be a silent
// NaN, and every refusal names something.
TEST(Hostile, MutatedModelsAreRefusedOrSafe) {
    const auto bytes = io::readFile(shipped());
    const io::Container seed = io::Container::parse(bytes.data(), bytes.size());
    ASSERT_EQ(fuzz::exercise(bytes.data(), bytes.size()).kind, fuzz::Outcome::Loaded);
    int refused = 0, loaded = 0;
    for (uint64_t i = 0; i < 150; ++i) {
        Rng rng(0xC0FFEE + i);
        io::Container c = seed;
        const std::string what = fuzz::mutate(c, rng);
        const auto file = c.serialize();
        const fuzz::Outcome o = fuzz::exercise(file.data(), file.size());
        ASSERT_NE(o.kind, fuzz::Outcome::SilentNaN) << what << ": " << o.message;
        ASSERT_NE(o.kind, fuzz::Outcome::OutOfMemory) << what;
        if (o.kind == fuzz::Outcome::Refused) {
            ++refused;
            EXPECT_FALSE(o.message.empty()) << what;
        } else {
            ++loaded;
        }
    }
    EXPECT_GT(refused, 0);
    EXPECT_GT(loaded, 0);
}

// Mutations compound: a value an earlier edit made infinite or huge is edited
// again (found by the native campaign: "inf" metadata cast to an integer, UB).
// The sanitizer build runs this; every edit keeps integers in range.
TEST(Hostile, TheMutatorEditsValuesAnEarlierEditLeftExtreme) {
    io::Container c;
    for (const char* v : {"inf", "-inf", "nan", "1e309", "9.3e18", "-9.3e18"}) c.setMeta(std::string("m") + v, v);
    io::Array ints{io::DType::I32, {2}, std::vector<uint8_t>(8)};
    const int32_t extremes[] = {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::min()};
    std::memcpy(ints.bytes.data(), extremes, sizeof extremes);
    c.put("ints", ints);
    io::Array reals{io::DType::F64, {2}, std::vector<uint8_t>(16)};
    const double huge[] = {1e300, -HUGE_VAL};
    std::memcpy(reals.bytes.data(), huge, sizeof huge);
    c.put("reals", reals);
    for (uint64_t i = 0; i < 2000; ++i) {
        Rng rng(i);
        io::Container m = c;
        EXPECT_FALSE(fuzz::mutateOnce(m, rng).empty());
        for (const auto& [key, value] : m.allMeta()) {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(value.c_str(), &end, 10);
            // (the junk values include integers out of any range on purpose: ERANGE)
            if (end != value.c_str() && !*end && errno != ERANGE)
                EXPECT_LE(std::fabs(double(v)), 0x1p62) << key << " = " << value;
        }
    }
}

}  // namespace
}  // namespace mp
