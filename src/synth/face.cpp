#include "synth/face.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "aam/retarget.hpp"
#include "io/atomic_file.hpp"
#include "io/container.hpp"
#include "synth/synthesizer.hpp"

namespace mp::synth {

namespace {

const std::string kInfo = "info/";
constexpr int kPoints = 68;

std::string framePrefix(size_t k) { return "face/mouth/" + std::to_string(k) + "/"; }

// The mouth frames are JPEG: a tenth of PNG's size, and the regression they
// feed averages over dozens of them (PNG for the photo itself, drawn as it is).
constexpr int kMouthFrameQuality = 90;

// An image (PNG or JPEG) of at most Face::kMaxSide a side, decoded.
aam::Image readImage(const io::Container& c, const std::string& name) {
    const std::vector<uint8_t>& png = c.bytes(name);
    int w = 0, h = 0;
    if (!aam::imageSize(png.data(), png.size(), w, h)) throw io::FormatError(name + ": not an image");
    if (w < 16 || h < 16 || w > Face::kMaxSide || h > Face::kMaxSide)
        throw io::FormatError(name + ": " + std::to_string(w) + "x" + std::to_string(h) + " pixels, expected 16.." +
                              std::to_string(Face::kMaxSide) + " a side");
    try {
        return aam::decodeImage(png.data(), png.size());
    } catch (const std::runtime_error& e) {
        throw io::FormatError(name + ": " + e.what());
    }
}

// 68 finite points inside the image.
aam::Shape readLandmarks(const io::Container& c, const std::string& name, const aam::Image& image) {
    const aam::Shape lm = c.vector(name);
    if (lm.size() != 2 * kPoints || !lm.allFinite()) throw io::FormatError(name + ": expected 68 finite points");
    for (int i = 0; i < kPoints; ++i)
        if (lm[2 * i] < 0 || lm[2 * i] > image.width - 1 || lm[2 * i + 1] < 0 || lm[2 * i + 1] > image.height - 1)
            throw io::FormatError(name + ": point " + std::to_string(i) + " lies outside the image");
    return lm;
}

}  // namespace

std::vector<uint8_t> Face::serialize() const {
    io::Container c(kKind, kVersion);
    c.putBytes("face/image_png", aam::encodePng(image));
    c.putVector("face/landmarks", landmarks);
    c.setMeta("face/mouth_frames", std::to_string(mouthFrames.size()));
    for (size_t k = 0; k < mouthFrames.size(); ++k) {
        c.putBytes(framePrefix(k) + "image_jpeg", aam::encodeJpeg(mouthFrames[k].image, kMouthFrameQuality));
        c.putVector(framePrefix(k) + "landmarks", mouthFrames[k].landmarks);
    }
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
    f.image = readImage(c, "face/image_png");
    f.landmarks = readLandmarks(c, "face/landmarks", f.image);
    const double frames = c.hasMeta("face/mouth_frames") ? c.metaNumber("face/mouth_frames") : 0;
    if (!(frames == 0 || (frames >= aam::kMinMouthFrames && frames <= kMaxMouthFrames)) || frames != std::floor(frames))
        throw io::FormatError("face/mouth_frames: expected 0 or a whole number in " + std::to_string(aam::kMinMouthFrames) +
                              ".." + std::to_string(kMaxMouthFrames));
    for (size_t k = 0; k < size_t(frames); ++k) {
        aam::FaceFrame m;
        m.image = readImage(c, framePrefix(k) + "image_jpeg");
        m.landmarks = readLandmarks(c, framePrefix(k) + "landmarks", m.image);
        f.mouthFrames.push_back(std::move(m));
    }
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
    model.drawnFace = aam::retarget(model.aam, restParams(model), face.image, face.landmarks, {}, face.mouthFrames);
}

}  // namespace mp::synth
