#include "synth/face.hpp"

#include <algorithm>
#include <stdexcept>

#include "aam/retarget.hpp"
#include "io/atomic_file.hpp"
#include "io/container.hpp"
#include "synth/synthesizer.hpp"

namespace mp::synth {

namespace {
const std::string kInfo = "info/";
constexpr int kPoints = 68;
}  // namespace

std::vector<uint8_t> Face::serialize() const {
    io::Container c(kKind, kVersion);
    c.putBytes("face/image_png", aam::encodePng(image));
    c.putVector("face/landmarks", landmarks);
    for (const auto& [k, v] : info) c.setMeta(kInfo + k, v);
    return c.serialize();
}

void Face::save(const std::string& path) const {
    const std::vector<uint8_t> bytes = serialize();
    io::writeFileAtomic(path, bytes.data(), bytes.size());
}

Face Face::fromBytes(const uint8_t* data, size_t size) {
    const io::Container c = io::Container::parse(data, size);
    c.requireKind(kKind, kVersion);
    Face f;
    const std::vector<uint8_t>& png = c.bytes("face/image_png");
    int w = 0, h = 0;
    if (!aam::imageSize(png.data(), png.size(), w, h)) throw io::FormatError("face/image_png: not an image");
    if (w < 16 || h < 16 || w > kMaxSide || h > kMaxSide)
        throw io::FormatError("face/image_png: " + std::to_string(w) + "x" + std::to_string(h) +
                              " pixels, expected 16.." + std::to_string(kMaxSide) + " a side");
    try {
        f.image = aam::decodeImage(png.data(), png.size());
    } catch (const std::runtime_error& e) {
        throw io::FormatError(std::string("face/image_png: ") + e.what());
    }
    f.landmarks = c.vector("face/landmarks");
    if (f.landmarks.size() != 2 * kPoints || !f.landmarks.allFinite())
        throw io::FormatError("face/landmarks: expected 68 finite points");
    for (int i = 0; i < kPoints; ++i)
        if (f.landmarks[2 * i] < 0 || f.landmarks[2 * i] > w - 1 || f.landmarks[2 * i + 1] < 0 ||
            f.landmarks[2 * i + 1] > h - 1)
            throw io::FormatError("face/landmarks: point " + std::to_string(i) + " lies outside the image");
    for (const auto& [k, v] : c.allMeta())
        if (k.rfind(kInfo, 0) == 0) f.info[k.substr(kInfo.size())] = v;
    return f;
}

Face Face::load(const std::string& path) {
    const auto bytes = io::readContainerFile(path);
    try {
        return fromBytes(bytes.data(), bytes.size());
    } catch (const io::FormatError& e) {
        throw io::FormatError(path + ": " + e.what());
    }
}

Eigen::VectorXf restParams(const Model& model) {
    // Two seconds of silence; the last second, once the live normalisation has settled.
    constexpr double kRate = 16000;
    const std::vector<float> silence(size_t(2 * kRate), 0.f);
    const SynthResult r = synthesize(model, silence.data(), silence.size(), kRate);
    const Eigen::Index last = std::max<Eigen::Index>(1, r.params.rows() / 2);
    return r.params.bottomRows(last).colwise().mean().transpose();
}

void attachFace(Model& model, const Face& face) {
    model.drawnFace.reset();  // the rest face is the model's own speaker's
    model.drawnFace = aam::retarget(model.aam, restParams(model), face.image, face.landmarks);
}

}  // namespace mp::synth
