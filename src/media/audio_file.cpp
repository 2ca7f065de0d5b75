#include "media/audio_file.hpp"

#include <sndfile.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "audio/pcm.hpp"
#include "media/subprocess.hpp"

namespace mp::media {
namespace {

std::runtime_error fail(const std::string& path, const std::string& what) {
    return std::runtime_error("cannot read audio from '" + path + "': " + what);
}

std::string lowerExtension(const std::string& path) {
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

bool isSndfileFormat(const std::string& ext) {
    for (const char* e : {"wav", "wave", "flac", "ogg", "oga", "aif", "aiff", "au"})
        if (ext == e) return true;
    return false;
}

// The rate check comes first so its message wins.
AudioData start(const std::string& path, double rate, int channels) {
    try {
        audio::validateSampleRate(rate, path.c_str());
    } catch (const std::invalid_argument& e) {
        throw fail(path, e.what());
    }
    AudioData a;
    a.sampleRate = rate;
    a.channels = channels;
    return a;
}

// Interleaved blocks are down-mixed as they arrive: the decoded audio is
// held once, as mono (a 30-minute stereo file is not held three times).
constexpr size_t kBlockFrames = 1 << 15;

void appendBlock(const std::string& path, AudioData& a, const float* interleaved, size_t frames) {
    try {
        audio::downmixAppend(interleaved, frames, a.channels, a.samples, a.samples.size());
    } catch (const std::invalid_argument& e) {
        throw fail(path, e.what());
    }
}

AudioData readWithSndfile(const std::string& path) {
    SF_INFO info{};
    SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
    if (!f) throw fail(path, std::string("not a valid audio file (libsndfile: ") + sf_strerror(nullptr) + ")");
    std::unique_ptr<SNDFILE, int (*)(SNDFILE*)> closer(f, sf_close);
    if (info.channels < 1 || info.channels > 1024) throw fail(path, "the file declares no channels or too many");
    AudioData a = start(path, info.samplerate, info.channels);
    if (info.frames > 0) a.samples.reserve(size_t(info.frames));
    std::vector<float> block(kBlockFrames * size_t(info.channels));
    for (;;) {
        const sf_count_t got = sf_readf_float(f, block.data(), sf_count_t(kBlockFrames));
        if (got < 0) throw fail(path, sf_strerror(f));
        if (got == 0) break;
        appendBlock(path, a, block.data(), size_t(got));
    }
    return a;
}

// The last few non-empty lines of a tool's error output, on one line.
std::string summarize(const std::string& log) {
    std::vector<std::string> lines;
    std::istringstream in(log);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    std::string s;
    for (size_t i = lines.size() > 3 ? lines.size() - 3 : 0; i < lines.size(); ++i) s += (s.empty() ? "" : " | ") + lines[i];
    return s.empty() ? "no error output" : s;
}

// Runs a tool to completion; its stdout, exit status and error text.
struct ToolRun {
    std::string out, errors;
    int status = 0;
};
ToolRun run(const std::vector<std::string>& argv) {
    Subprocess p(argv);
    ToolRun r;
    r.out = p.readAll();
    r.status = p.wait();
    r.errors = p.errorText();
    return r;
}

AudioData readWithFfmpeg(const std::string& path) {
    // "file:" keeps ffmpeg from reading a path like "a:b.mp4" as a protocol.
    const std::string input = "file:" + path;
    ToolRun probe;
    try {
        probe = run({"ffprobe", "-v", "error", "-select_streams", "a:0", "-show_entries", "stream=sample_rate,channels",
                     "-of", "default=noprint_wrappers=1", input});
    } catch (const std::runtime_error&) {
        throw fail(path, "ffprobe/ffmpeg is not installed (needed for this format)");
    }
    if (probe.status != 0) throw fail(path, "ffprobe cannot open it: " + summarize(probe.errors));
    double rate = 0.0;
    int channels = 0;
    std::istringstream lines(probe.out);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("sample_rate=", 0) == 0) rate = std::atof(line.c_str() + 12);
        if (line.rfind("channels=", 0) == 0) channels = std::atoi(line.c_str() + 9);
    }
    if (channels < 1) throw fail(path, "it has no audio track");
    try {
        audio::validateSampleRate(rate, path.c_str());
    } catch (const std::invalid_argument& e) {
        throw fail(path, e.what());
    }
    AudioData a = start(path, rate, channels);
    Subprocess ffmpeg({"ffmpeg", "-nostdin", "-v", "error", "-i", input, "-map", "0:a:0", "-vn", "-f", "f32le",
                       "-acodec", "pcm_f32le", "-"});
    const size_t frameBytes = sizeof(float) * static_cast<size_t>(channels);
    std::vector<float> block(kBlockFrames * size_t(channels));
    for (;;) {
        const size_t got = ffmpeg.read(block.data(), block.size() * sizeof(float));
        if (got / frameBytes) appendBlock(path, a, block.data(), got / frameBytes);
        if (got < block.size() * sizeof(float)) break;  // end of stream
    }
    const int status = ffmpeg.wait();
    if (status != 0) throw fail(path, "ffmpeg failed to decode the audio: " + summarize(ffmpeg.errorText()));
    if (a.samples.empty()) throw fail(path, "its audio track is empty");
    a.samples.shrink_to_fit();
    return a;
}

}  // namespace

AudioData readAudio(const std::string& path) {
    struct stat st{};
    if (stat(path.c_str(), &st) != 0) throw fail(path, std::strerror(errno));
    if (S_ISDIR(st.st_mode)) throw fail(path, "it is a directory");
    if (access(path.c_str(), R_OK) != 0) throw fail(path, std::strerror(errno));
    return isSndfileFormat(lowerExtension(path)) ? readWithSndfile(path) : readWithFfmpeg(path);
}

}  // namespace mp::media
