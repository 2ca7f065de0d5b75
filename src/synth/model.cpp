#include "synth/model.hpp"

#include <cmath>

#include "io/atomic_file.hpp"

namespace mp::synth {

namespace {
const std::string kInfo = "info/";
}

void Model::save(io::Container& c) const {
    c = io::Container(kKind, kVersion);
    front.save(c, "front/");
    encoder.save(c, "encoder/", nn::WeightFormat::F16);
    sgplvm.save(c, "gp/");
    c.putVector("synth/gain", gain);
    aam.save(c, "aam/");
    if (avatar) avatar->save(c, "avatar/");
    for (const auto& [k, v] : info) c.setMeta(kInfo + k, v);
}

void Model::save(const std::string& path) const {
    io::Container c;
    save(c);
    c.save(path);
}

Model Model::load(const io::Container& c) {
    if (c.hasMeta("kind") && c.meta("kind") == kKind && c.hasMeta("kind_version") &&
        c.meta("kind_version") == "1")
        throw io::FormatError("this is a model of mouthpiece 0.1 (MFCC at 25 Hz, version 1), which this version no "
                              "longer reads: retrain it with `mouthpiece train`");
    c.requireKind(kKind, kVersion);
    Model m;
    m.front = FrontEndConfig::load(c, "front/");
    m.encoder = nn::Network::load(c, "encoder/");
    m.sgplvm = gp::SgplvmInference::load(c, "gp/");
    m.gain = c.vector("synth/gain");
    m.aam = aam::AamModel::load(c, "aam/");
    if (c.has("avatar/rest")) m.avatar = AvatarCalibration::load(c, "avatar/");
    for (const auto& [k, v] : c.allMeta())
        if (k.rfind(kInfo, 0) == 0) m.info[k.substr(kInfo.size())] = v;
    auto inconsistent = [](const std::string& what) { return io::FormatError("model is inconsistent: " + what); };
    if (m.encoder.inputs() != m.front.dim())
        throw inconsistent("the encoder reads " + std::to_string(m.encoder.inputs()) + " values per frame, the front end gives " +
                           std::to_string(m.front.dim()));
    if (m.encoder.outputs() != m.sgplvm.latentDim())
        throw inconsistent("the encoder gives " + std::to_string(m.encoder.outputs()) +
                           " latent dimensions, the GPs take " + std::to_string(m.sgplvm.latentDim()));
    if (m.sgplvm.audioDim() != m.front.dim())
        throw inconsistent("the audio GP predicts " + std::to_string(m.sgplvm.audioDim()) +
                           " audio features, the front end gives " + std::to_string(m.front.dim()));
    if (m.sgplvm.visualDim() != m.aam.paramCount())
        throw inconsistent("the visual GP predicts " + std::to_string(m.sgplvm.visualDim()) +
                           " parameters, the AAM has " + std::to_string(m.aam.paramCount()));
    if (m.gain.size() != m.aam.paramCount() || !m.gain.allFinite() || (m.gain.array() <= 0).any())
        throw io::FormatError("synth/gain: expected " + std::to_string(m.aam.paramCount()) +
                              " finite positive values");
    if (m.avatar && m.landmarkCount() != 68)
        throw inconsistent("avatar channels need 68 landmarks, the AAM has " + std::to_string(m.landmarkCount()));
    try {
        m.frameRates();
    } catch (const std::invalid_argument& e) {
        throw inconsistent(e.what());
    }
    return m;
}

Model Model::load(const std::string& path) {
    const auto bytes = io::readContainerFile(path);  // at most io::kMaxContainerBytes
    try {
        return fromBytes(bytes.data(), bytes.size());
    } catch (const io::FormatError& e) {
        throw io::FormatError(path + ": " + e.what());
    }
}

Model Model::fromBytes(const uint8_t* data, size_t size) { return load(io::Container::parse(data, size)); }

}  // namespace mp::synth
