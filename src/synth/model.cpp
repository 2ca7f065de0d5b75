#include "synth/model.hpp"

#include "io/atomic_file.hpp"

namespace mp::synth {

namespace {
const std::string kInfo = "info/";
}

void Model::save(io::Container& c) const {
    c = io::Container(kKind, kVersion);
    mfcc.save(c, "mfcc");
    cmvn.save(c, "cmvn");
    sgplvm.save(c, "gp/");
    aam.save(c, "aam/");
    for (const auto& [k, v] : info) c.setMeta(kInfo + k, v);
}

void Model::save(const std::string& path) const {
    io::Container c;
    save(c);
    c.save(path);
}

Model Model::load(const io::Container& c) {
    c.requireKind(kKind, kVersion);
    Model m;
    m.mfcc = audio::MfccConfig::load(c, "mfcc");
    m.cmvn = audio::RunningCmvnParams::load(c, "cmvn");
    m.sgplvm = gp::SgplvmInference::load(c, "gp/");
    m.aam = aam::AamModel::load(c, "aam/");
    for (const auto& [k, v] : c.allMeta())
        if (k.rfind(kInfo, 0) == 0) m.info[k.substr(kInfo.size())] = v;
    if (m.cmvn.prior.mean.size() != m.mfcc.dim() || m.sgplvm.audioDim() != m.mfcc.dim())
        throw io::FormatError("model is inconsistent: MFCC dimension " + std::to_string(m.mfcc.dim()) +
                              ", normaliser " + std::to_string(m.cmvn.prior.mean.size()) + ", audio GP " +
                              std::to_string(m.sgplvm.audioDim()));
    if (m.sgplvm.visualDim() != m.aam.paramCount())
        throw io::FormatError("model is inconsistent: the visual GP predicts " + std::to_string(m.sgplvm.visualDim()) +
                              " parameters, the AAM has " + std::to_string(m.aam.paramCount()));
    if (!m.sgplvm.hasBackConstraint())
        throw io::FormatError("model has no back-constraint: it cannot initialise latent points from audio");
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
