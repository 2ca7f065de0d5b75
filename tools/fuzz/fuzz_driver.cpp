// Seeded mutation driver: every case is a structured mutation of a seed file
// (tools/fuzz/mutator.cpp), re-sealed with valid checksums, then put through
// exercise(). The same program runs natively (under AddressSanitizer + UBSan
// in build/asan) and as WebAssembly in Node (build/wasm/tools/fuzz/mp_fuzz.cjs), so both see the
// same files: case i of seed s is the same bytes everywhere.
//
//   mp_fuzz SEED_FILE [--seed S] [--cases N] [--first I] [--seconds T]
//                     [--save-dir DIR] [--replay FILE...] [--face-on MODEL]
//
// With --face-on the seed (and every replayed file) is a face file, and each
// case is attached to MODEL and drawn (exerciseFace) instead of loaded as a model.
//
// Prints a tally (cases, refused, loaded, runtime errors, silent NaN,
// out-of-memory, slow cases over 10 s of CPU time, distinct refusal messages, peak
// memory) and exits 1 if any case was a silent NaN, ran out of memory or
// took over 10 s of CPU time. A crash ends the process with the case's number printed
// first (and the file saved with --save-dir), so `--first I --cases 1`
// replays it.
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#ifdef __EMSCRIPTEN__
#include <emscripten/heap.h>
#else
#include <sys/resource.h>
#include <unistd.h>
#endif

#include "audio/vtln.hpp"
#include "exercise.hpp"
#include "io/atomic_file.hpp"
#include "mutator.hpp"
#include "synth/model.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSlowSeconds = 10.0;

// The case being run, for the crash report.
volatile long long g_case = -1;
std::vector<uint8_t> g_bytes;
std::string g_saveDir;
const char* g_extension = ".mpm";  // of saved cases: ".mpf" when they are faces

void saveCurrent(const char* tag) {
    if (g_saveDir.empty() || g_bytes.empty()) return;
    const std::string path = g_saveDir + "/" + tag + "-" + std::to_string(g_case) + g_extension;
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(g_bytes.data(), 1, g_bytes.size(), f);
        std::fclose(f);
        std::fprintf(stderr, "mp_fuzz: saved %s\n", path.c_str());
    }
}

void onDeath() {
    std::fprintf(stderr, "mp_fuzz: CRASH on case %lld\n", (long long)g_case);
    saveCurrent("crash");
}

#ifndef __EMSCRIPTEN__
extern "C" void __sanitizer_set_death_callback(void (*)(void)) __attribute__((weak));
void onSignal(int sig) {
    onDeath();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}
void onAlarm(int) {
    std::fprintf(stderr, "mp_fuzz: HANG: case %lld still running after 120 s\n", (long long)g_case);
    saveCurrent("hang");
    std::_Exit(3);
}
#endif

double peakMemoryMiB() {
#ifdef __EMSCRIPTEN__
    return double(emscripten_get_heap_size()) / (1 << 20);  // WASM memory never shrinks: its peak
#else
    struct rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
#endif
}

int usage() {
    std::fprintf(stderr,
                 "usage: mp_fuzz SEED_FILE [--seed S] [--cases N] [--first I] [--seconds T] [--save-dir DIR] "
                 "[--replay FILE...] [--face-on MODEL]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage();
    const std::string seedFile = argv[1];
    uint64_t seed = 1;
    long long cases = 1000, first = 0;
    double seconds = 0;
    std::vector<std::string> replay;
    std::string faceModelFile;
    bool verbose = false;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "mp_fuzz: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--cases") cases = std::atoll(next().c_str());
        else if (a == "--first") first = std::atoll(next().c_str());
        else if (a == "--seconds") seconds = std::atof(next().c_str());
        else if (a == "--save-dir") g_saveDir = next();
        else if (a == "--verbose") verbose = true;
        else if (a == "--face-on") faceModelFile = next();
        else if (a == "--replay") {
            while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) replay.push_back(argv[++i]);
        } else return usage();
    }
#ifndef __EMSCRIPTEN__
    if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(onDeath);
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, onSignal);
    std::signal(SIGALRM, onAlarm);
#endif

    std::optional<mp::synth::Model> faceModel;
    if (!faceModelFile.empty()) {
        faceModel = mp::synth::Model::load(faceModelFile);
        g_extension = ".mpf";
    }
    const auto exercise = [&](const std::vector<uint8_t>& bytes) {
        return faceModel ? mp::fuzz::exerciseFace(bytes.data(), bytes.size(), *faceModel)
                         : mp::fuzz::exercise(bytes.data(), bytes.size());
    };

    const std::vector<uint8_t> seedBytes = mp::io::readFile(seedFile);
    const mp::io::Container seedContainer = mp::io::Container::parse(seedBytes.data(), seedBytes.size());
    // Mutations of a seed that is itself refused would test nothing past the refusal.
    if (const mp::fuzz::Outcome o = exercise(seedBytes); o.kind != mp::fuzz::Outcome::Loaded) {
        std::fprintf(stderr, "mp_fuzz: the seed %s does not load: %s\n", seedFile.c_str(), o.message.c_str());
        return 2;
    }
    if (seedContainer.hasMeta("vtln/warps")) mp::audio::VtlnModel::load(seedContainer, "vtln");

    std::map<std::string, long long> counts;
    std::set<std::string> messages;
    long long slow = 0, run = 0;
    double slowest = 0;
    long long slowestCase = -1;
    int failures = 0;
    const auto start = Clock::now();
    const auto runOne = [&](long long id, const std::string& what) {
        g_case = id;
#ifndef __EMSCRIPTEN__
        alarm(120);
#endif
        // The case's own CPU time: on a busy machine (or niced) its wall time
        // measures the neighbours. In WASM, clock() is wall time.
        const std::clock_t t0 = std::clock();
        const mp::fuzz::Outcome o = exercise(g_bytes);
        const double dt = double(std::clock() - t0) / CLOCKS_PER_SEC;
#ifndef __EMSCRIPTEN__
        alarm(0);
#endif
        ++run;
        ++counts[mp::fuzz::kindName(o.kind)];
        if (o.kind == mp::fuzz::Outcome::Refused || o.kind == mp::fuzz::Outcome::RuntimeError) {
            messages.insert(o.message);
            if (o.message.empty()) {
                std::fprintf(stderr, "mp_fuzz: case %lld refused with an empty message (%s)\n", id, what.c_str());
                ++failures;
            }
        }
        if (dt > slowest) slowest = dt, slowestCase = id;
        const bool bad = o.kind == mp::fuzz::Outcome::SilentNaN || o.kind == mp::fuzz::Outcome::OutOfMemory ||
                         dt > kSlowSeconds;
        if (dt > kSlowSeconds) ++slow;
        if (bad) {
            ++failures;
            std::fprintf(stderr, "mp_fuzz: FAIL case %lld (%s, %.1f s): %s -- %s\n", id, mp::fuzz::kindName(o.kind),
                         dt, o.message.c_str(), what.c_str());
            saveCurrent("fail");
        } else if (verbose) {
            std::fprintf(stderr, "case %lld: %s (%.3f s): %s -- %s\n", id, mp::fuzz::kindName(o.kind), dt,
                         o.message.c_str(), what.c_str());
        }
    };

    for (size_t r = 0; r < replay.size(); ++r) {
        g_bytes = mp::io::readFile(replay[r]);
        runOne(-1 - (long long)r, replay[r]);
    }
    for (long long i = first; i < first + cases; ++i) {
        if (seconds > 0 && std::chrono::duration<double>(Clock::now() - start).count() > seconds) break;
        // Case i depends only on (seed, i).
        mp::Rng rng(seed * 0x9E3779B97F4A7C15ull + uint64_t(i) * 0xD1B54A32D192ED03ull + 1);
        mp::io::Container c = seedContainer;
        const std::string what = mp::fuzz::mutate(c, rng);
        g_bytes = c.serialize();
        runOne(i, what);
        if (run % 1000 == 0)
            std::fprintf(stderr, "mp_fuzz: %lld cases, %.0f s, peak %.0f MiB\n", run,
                         std::chrono::duration<double>(Clock::now() - start).count(), peakMemoryMiB());
    }
    const double total = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("mp_fuzz: seed %llu, cases %lld..%lld: %lld run in %.0f s\n", (unsigned long long)seed, first,
                first + run - 1 - (long long)replay.size(), run, total);
    std::printf("  refused %lld, loaded %lld, runtime errors %lld, silent NaN %lld, out of memory %lld, "
                "over %.0f s %lld (slowest %.2f s, case %lld), crashes 0\n",
                counts["refused"], counts["loaded"], counts["runtime-error"], counts["silent-nan"],
                counts["out-of-memory"], kSlowSeconds, slow, slowest, slowestCase);
    std::printf("  distinct refusal/error messages %zu, peak memory %.0f MiB\n", messages.size(), peakMemoryMiB());
    return failures ? 1 : 0;
}
