#include "exercise.hpp"

#include <cmath>
#include <memory>
#include <new>
#include <stdexcept>
#include <vector>

#include "aam/texture_images.hpp"
#include "audio/vtln.hpp"
#include "io/container.hpp"
#include "synth/face.hpp"
#include "synth/model.hpp"
#include "synth/synthesizer.hpp"

namespace mp::fuzz {
namespace {

// 0.48 s of a voiced-sounding test signal at 16 kHz: 12 frames of 40 ms.
const std::vector<float>& testAudio() {
    static const std::vector<float> pcm = [] {
        std::vector<float> s(7680);
        uint64_t noise = 12345;
        for (size_t i = 0; i < s.size(); ++i) {
            const double t = double(i) / 16000.0;
            noise = noise * 6364136223846793005ull + 1442695040888963407ull;
            const double n = double(noise >> 40) / double(1 << 24) - 0.5;
            s[i] = float(0.3 * std::sin(2 * M_PI * (140 + 60 * t) * t) * (0.5 + 0.5 * std::sin(2 * M_PI * 3 * t)) +
                         0.05 * n);
        }
        return s;
    }();
    return pcm;
}

bool finite(const Eigen::MatrixXf& m) { return m.allFinite(); }

std::string checkResult(const synth::SynthResult& r, const char* what) {
    if (!finite(r.params)) return std::string(what) + ": params not finite";
    if (!finite(r.landmarks)) return std::string(what) + ": landmarks not finite";
    if (!r.variance.allFinite()) return std::string(what) + ": variance not finite";
    if (r.frames() == 0) return std::string(what) + ": no frames";
    return {};
}

Outcome use(const synth::Model& model) {
    const auto& pcm = testAudio();
    synth::SynthOptions bc;
    bc.refineIterations = 3;
    const synth::SynthResult a = synth::synthesize(model, pcm.data(), pcm.size(), 16000.0, bc);
    if (auto bad = checkResult(a, "offline bc"); !bad.empty()) return {Outcome::SilentNaN, bad};
    synth::SynthOptions hmm;
    hmm.init = synth::LatentInit::Hmm;
    hmm.refineIterations = 0;
    const synth::SynthResult b = synth::synthesize(model, pcm.data(), pcm.size(), 16000.0, hmm);
    if (auto bad = checkResult(b, "offline hmm"); !bad.empty()) return {Outcome::SilentNaN, bad};

    // Streaming at 44.1 kHz (the resampler's path).
    std::vector<float> pcm44(size_t(pcm.size() * 44100 / 16000));
    for (size_t i = 0; i < pcm44.size(); ++i) pcm44[i] = pcm[size_t(i * 16000 / 44100)];
    synth::StreamingSynthesizer stream(model, 44100.0);
    std::string bad;
    int frames = 0;
    const auto check = [&](const synth::StreamFrame& f) {
        ++frames;
        for (int i = 0; i < model.paramCount(); ++i)
            if (!std::isfinite(f.params[i])) bad = "stream: params not finite";
        for (int i = 0; i < 2 * model.landmarkCount(); ++i)
            if (!std::isfinite(f.landmarks[i])) bad = "stream: landmarks not finite";
        if (!std::isfinite(f.variance)) bad = "stream: variance not finite";
    };
    for (size_t i = 0; i < pcm44.size(); i += 128)
        stream.push(pcm44.data() + i, std::min<size_t>(128, pcm44.size() - i), check);
    stream.finish(check);
    if (!bad.empty()) return {Outcome::SilentNaN, bad};
    if (frames == 0) return {Outcome::SilentNaN, "stream: no frames"};

    // What the GPU renderer gets, and the CPU renderer's frame.
    const aam::TextureImages t = aam::textureImages(model.aam);
    for (float s : t.basisScale)
        if (!std::isfinite(s)) return {Outcome::SilentNaN, "appearance: basis scale not finite"};
    const Eigen::VectorXf c = a.params.row(0).transpose();
    const aam::Image frame = model.aam.render(c);
    if (frame.width != model.aam.frameWidth()) return {Outcome::SilentNaN, "render: wrong size"};
    return {Outcome::Loaded, {}};
}

// A VTLN section (the fuzz seed has one, a model may): loaded, then one
// second of log-mel candidates (speech and pauses) through the online estimator.
std::string useVtln(const io::Container& c) {
    if (!c.hasMeta("vtln/warps")) return {};
    const audio::VtlnModel m = audio::VtlnModel::load(c, "vtln");
    std::vector<Eigen::MatrixXf> candidates(m.params.warps.size());
    for (size_t k = 0; k < candidates.size(); ++k) {
        candidates[k].resize(100, m.dim());
        for (Eigen::Index t = 0; t < 100; ++t)
            for (Eigen::Index d = 0; d < m.dim(); ++d)
                candidates[k](t, d) = float((t / 25 % 2 ? 8.0 : -2.0) + std::sin(0.1 * t * (d + 1) + double(k)));
    }
    const audio::VtlnResult r = audio::normalizeWithVtln(m, candidates);
    if (!r.features.allFinite()) return "vtln: features not finite";
    for (double w : r.warps)
        if (!std::isfinite(w)) return "vtln: warp not finite";
    return {};
}

// Offline synthesis on the face attached to `model`, and one frame of it drawn.
Outcome useFace(const synth::Model& model) {
    const auto& pcm = testAudio();
    const synth::SynthResult r = synth::synthesize(model, pcm.data(), pcm.size(), 16000.0);
    if (auto bad = checkResult(r, "face"); !bad.empty()) return {Outcome::SilentNaN, bad};
    const aam::Image frame = model.drawn().render(r.params.row(r.params.rows() / 2).transpose());
    if (frame.width != model.drawn().frameWidth() || frame.rgb.size() != size_t(frame.width) * frame.height * 3)
        return {Outcome::SilentNaN, "face render: wrong size"};
    return {Outcome::Loaded, {}};
}

}  // namespace

const char* kindName(Outcome::Kind k) {
    switch (k) {
        case Outcome::Refused: return "refused";
        case Outcome::Loaded: return "loaded";
        case Outcome::RuntimeError: return "runtime-error";
        case Outcome::SilentNaN: return "silent-nan";
        case Outcome::OutOfMemory: return "out-of-memory";
    }
    return "?";
}

Outcome exercise(const uint8_t* data, size_t size) {
    std::unique_ptr<synth::Model> model;
    try {
        const io::Container c = io::Container::parse(data, size);
        try {  // a refused VTLN section is fine; a loaded one must give finite output
            if (const std::string bad = useVtln(c); !bad.empty()) return {Outcome::SilentNaN, bad};
        } catch (const io::FormatError&) {
        }
        try {
            model = std::make_unique<synth::Model>(synth::Model::load(c));
        } catch (const io::FormatError&) {
            // The model loads its AAM last: the AAM on its own too, as `mouthpiece aam` and `render` load it.
            try {
                aam::AamModel::load(c, "aam/");
            } catch (const io::FormatError&) {
            }
            throw;
        }
    } catch (const std::bad_alloc&) {
        return {Outcome::OutOfMemory, "bad_alloc while loading"};
    } catch (const std::exception& e) {
        return {Outcome::Refused, e.what()};
    }
    try {
        return use(*model);
    } catch (const std::bad_alloc&) {
        return {Outcome::OutOfMemory, "bad_alloc while synthesising"};
    } catch (const std::exception& e) {
        return {Outcome::RuntimeError, e.what()};
    }
}

Outcome exerciseFace(const uint8_t* data, size_t size, synth::Model& model) {
    try {
        synth::attachFace(model, synth::Face::fromBytes(data, size));
    } catch (const std::bad_alloc&) {
        return {Outcome::OutOfMemory, "bad_alloc while loading the face"};
    } catch (const std::exception& e) {
        return {Outcome::Refused, e.what()};
    }
    try {
        return useFace(model);
    } catch (const std::bad_alloc&) {
        return {Outcome::OutOfMemory, "bad_alloc while synthesising on the face"};
    } catch (const std::exception& e) {
        return {Outcome::RuntimeError, e.what()};
    }
}

}  // namespace mp::fuzz
