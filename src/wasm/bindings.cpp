// Embind bindings: the JS face of mp_core. Only marshalling lives here (JS
// values in, C++ calls, JS values out); all behaviour is in the core modules.
#include <emscripten/bind.h>
#include <emscripten/emscripten.h>
#include <emscripten/val.h>

#include <array>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "aam/texture_images.hpp"
#include "audio/mfcc.hpp"
#include "io/container.hpp"
#include "synth/face.hpp"
#include "synth/model.hpp"
#include "synth/synthesizer.hpp"

namespace {

using emscripten::val;

// A JS exception is not bound to run the C++ destructors of the frames it
// unwinds, so the message sits in static storage rather than in a local.
EM_JS(void, throwJsError, (const char* message), { throw new Error(UTF8ToString(message)); });

// Runs a call into the core and turns any C++ exception into a JS Error carrying
// e.what(); without this JS would see an opaque exception object instead.
template <class F>
auto rethrowAsJsError(F&& call) -> decltype(call()) {
    static std::string message;
    try {
        return call();
    } catch (const std::exception& e) {
        message = e.what();
    } catch (...) {
        message = "unknown C++ exception";
    }
    // Thrown outside the handler so the C++ exception has been released.
    throwJsError(message.c_str());
    __builtin_unreachable();
}

// Copies a JS typed array of the given type (e.g. "Float32Array") into `out`
// with one TypedArray.prototype.set into a view of WASM memory; `what` names
// the argument in the error for anything else.
template <class T>
void copyFromJs(const val& array, const char* type, const char* what, std::vector<T>& out) {
    if (!array.instanceof(val::global(type)))
        throw std::invalid_argument(std::string(what) + " must be a " + type);
    out.resize(array["length"].as<size_t>());
    val(emscripten::typed_memory_view(out.size(), out.data())).call<void>("set", array);
}

// A JS-owned copy of `n` values at `p` in a typed array of the given type (a
// view alone would be detached when WASM memory grows).
template <class T>
val typedArrayCopy(const char* type, const T* p, size_t n) {
    return val::global(type).new_(val(emscripten::typed_memory_view(n, p)));
}
val float32ArrayCopy(const float* p, size_t n) { return typedArrayCopy("Float32Array", p, n); }

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// { meta: {key: value}, arrays: [{name, dtype, shape}] } of a container's bytes.
val inspectContainer(const val& bytes) {
    return rethrowAsJsError([&] {
        std::vector<uint8_t> data;
        copyFromJs(bytes, "Uint8Array", "inspectContainer: bytes", data);
        const auto c = mp::io::Container::parse(data.data(), data.size());
        val meta = val::object();
        for (const auto& [key, value] : c.allMeta()) meta.set(key, value);
        val arrays = val::array();
        for (const auto& [name, a] : c.arrays()) {
            val shape = val::array();
            for (uint64_t d : a.shape) shape.call<void>("push", static_cast<double>(d));
            val entry = val::object();
            entry.set("name", name);
            entry.set("dtype", std::string(mp::io::dtypeName(a.dtype)));
            entry.set("shape", shape);
            arrays.call<void>("push", entry);
        }
        val result = val::object();
        result.set("meta", meta);
        result.set("arrays", arrays);
        return result;
    });
}

// { data: Float32Array (frames x dim, row-major), frames, dim } of a whole
// mono buffer; `preset` is an MfccConfig preset name ("kaldi", "model" or "fbank").
val computeMfcc(const val& pcm, double sampleRate, const std::string& preset) {
    return rethrowAsJsError([&] {
        std::vector<float> samples;
        copyFromJs(pcm, "Float32Array", "computeMfcc: pcm", samples);
        const mp::io::MatrixRF m =
            mp::audio::computeMfcc(samples.data(), samples.size(), sampleRate, mp::audio::MfccConfig::preset(preset));
        val result = val::object();
        result.set("data", float32ArrayCopy(m.data(), size_t(m.size())));
        result.set("frames", double(m.rows()));
        result.set("dim", double(m.cols()));
        return result;
    });
}

// Streaming MFCC: push() chunks of any size, get the vectors they complete
// (dim floats each, concatenated); finish() flushes the rest. The vectors are
// identical whatever the chunking.
class MfccStream {
public:
    MfccStream(const std::string& preset, double sampleRate)
        : extractor_(rethrowAsJsError([&] {
              return mp::audio::MfccExtractor(mp::audio::MfccConfig::preset(preset), sampleRate);
          })) {}

    val push(const val& pcm) {
        return rethrowAsJsError([&] {
            copyFromJs(pcm, "Float32Array", "MfccStream.push: pcm", input_);
            output_.clear();
            extractor_.push(input_.data(), input_.size(), output_);
            return float32ArrayCopy(output_.data(), output_.size());
        });
    }

    val finish() {
        return rethrowAsJsError([&] {
            output_.clear();
            extractor_.finish(output_);
            return float32ArrayCopy(output_.data(), output_.size());
        });
    }

    int dim() const { return extractor_.dim(); }
    double framesEmitted() const { return double(extractor_.framesEmitted()); }
    double framePeriodSeconds() const { return extractor_.config().vectorPeriodSeconds(); }

private:
    mp::audio::MfccExtractor extractor_;
    std::vector<float> input_, output_;  // reused so a push allocates nothing once warm
};

// Avatar channels of a run of frames, flattened: mouthOpen (frames),
// blendshapes (frames x kBlendshapeCount), visemes (frames x kVisemeCount).
struct AvatarBatch {
    std::vector<float> mouthOpen, blendshapes, visemes;
    void clear() {
        mouthOpen.clear();
        blendshapes.clear();
        visemes.clear();
    }
    void add(const mp::synth::AvatarFrame& f) {
        mouthOpen.push_back(f.mouthOpen);
        blendshapes.insert(blendshapes.end(), f.blendshapes.begin(), f.blendshapes.end());
        visemes.insert(visemes.end(), f.visemes.begin(), f.visemes.end());
    }
    void setOn(val& out) const {
        out.set("mouthOpen", float32ArrayCopy(mouthOpen.data(), mouthOpen.size()));
        out.set("blendshapes", float32ArrayCopy(blendshapes.data(), blendshapes.size()));
        out.set("visemes", float32ArrayCopy(visemes.data(), visemes.size()));
    }
};

// The mouth interior for a GPU renderer (see web/index.d.ts, Interior).
val interiorAppearance(const mp::aam::MouthInterior& interior) {
    using mp::aam::MouthInterior;
    const std::vector<uint8_t> images = mp::aam::interiorImages(interior);
    std::vector<uint32_t> triangles;
    for (const auto& t : interior.warp().triangles())
        for (int v : t) triangles.push_back(uint32_t(MouthInterior::kInnerFirst + v));
    const mp::io::MatrixRF keys = interior.keys();
    val out = val::object();
    out.set("width", interior.warp().width());
    out.set("height", interior.warp().height());
    out.set("count", interior.count());
    out.set("exemplars", typedArrayCopy("Uint8Array", images.data(), images.size()));
    out.set("firstPoint", MouthInterior::kInnerFirst);
    out.set("texCoords", float32ArrayCopy(interior.warp().frameShape().data(), size_t(MouthInterior::kKeySize)));
    out.set("triangles", typedArrayCopy("Uint32Array", triangles.data(), triangles.size()));
    out.set("keys", float32ArrayCopy(keys.data(), size_t(keys.size())));
    out.set("keyScale", interior.keyScale());
    out.set("gain", interior.gain());
    out.set("blend", MouthInterior::kBlend);
    return out;
}

// The avatar channels' names, in their order: { blendshapes: [...], visemes: [...] }.
val avatarChannelNames() {
    val b = val::array(), v = val::array();
    for (const char* n : mp::synth::kBlendshapeNames) b.call<void>("push", std::string(n));
    for (const char* n : mp::synth::kVisemeNames) v.call<void>("push", std::string(n));
    val out = val::object();
    out.set("blendshapes", b);
    out.set("visemes", v);
    return out;
}

// A loaded model (.mpm). Streams share ownership, so deleting the JS Model
// while a stream lives cannot leave the stream pointing at freed memory.
class Model {
public:
    explicit Model(const val& bytes)
        : model_(rethrowAsJsError([&] {
              std::vector<uint8_t> data;
              copyFromJs(bytes, "Uint8Array", "Model: bytes", data);
              return std::make_shared<const mp::synth::Model>(mp::synth::Model::fromBytes(data.data(), data.size()));
          })) {}
    // The model drawing another person's face (a .mpf: synth/face.hpp).
    Model(const val& bytes, const val& face)
        : model_(rethrowAsJsError([&] {
              std::vector<uint8_t> data, faceData;
              copyFromJs(bytes, "Uint8Array", "Model: bytes", data);
              copyFromJs(face, "Uint8Array", "Model: face", faceData);
              auto m = std::make_shared<mp::synth::Model>(mp::synth::Model::fromBytes(data.data(), data.size()));
              try {
                  mp::synth::attachFace(*m, mp::synth::Face::fromBytes(faceData.data(), faceData.size()));
              } catch (const mp::io::FormatError& e) {
                  throw mp::io::FormatError(std::string("face file: ") + e.what());
              }
              return std::shared_ptr<const mp::synth::Model>(std::move(m));
          })) {}

    int paramCount() const { return model_->paramCount(); }
    int landmarkCount() const { return model_->landmarkCount(); }
    double fps() const { return model_->fps(); }  // of live and default offline synthesis
    // The file's provenance metadata ("info/..." keys without the prefix).
    val info() const {
        val out = val::object();
        for (const auto& [key, value] : model_->info) out.set(key, value);
        return out;
    }

    // { frames, fps, params: Float32Array(frames x P), landmarks: (frames x 2L), variance: (frames) }
    // of a whole mono buffer; `init` is "bc" or "hmm" (refined or "hmm": 25 fps).
    val synthesize(const val& pcm, double sampleRate, const std::string& init, int iterations) const {
        return rethrowAsJsError([&] {
            std::vector<float> samples;
            copyFromJs(pcm, "Float32Array", "synthesize: pcm", samples);
            if (iterations < 0 || iterations > mp::synth::kMaxRefineIterations)
                throw std::invalid_argument("synthesize: iterations must be 0.." +
                                            std::to_string(mp::synth::kMaxRefineIterations));
            const mp::synth::SynthOptions options{mp::synth::parseLatentInit(init), iterations};
            const mp::synth::SynthResult r = mp::synth::synthesize(*model_, samples.data(), samples.size(), sampleRate, options);
            // Row-major copies: the result matrices are column-major.
            const RowMat params = r.params, landmarks = r.landmarks;
            val out = val::object();
            out.set("frames", r.frames());
            out.set("fps", r.fps);
            out.set("params", float32ArrayCopy(params.data(), size_t(params.size())));
            out.set("landmarks", float32ArrayCopy(landmarks.data(), size_t(landmarks.size())));
            out.set("variance", float32ArrayCopy(r.variance.data(), size_t(r.variance.size())));
            if (model_->avatar) {
                AvatarBatch a;
                for (const auto& f : r.avatar) a.add(f);
                a.setOn(out);
            }
            return out;
        });
    }

    bool hasAvatar() const { return model_->avatar.has_value(); }

    // Everything a GPU renderer needs to draw the face (see web/index.d.ts, Appearance).
    val appearance() const {
        return rethrowAsJsError([&] {
            const mp::aam::AamModel& aam = model_->drawn();
            const mp::aam::AamModel::Parts& parts = aam.parts();
            const int points = aam.pointCount(), P = aam.paramCount();
            const RowMat shapeBasis = parts.shapeBasis;  // [2 * points][P]
            std::vector<uint32_t> triangles;
            for (const auto& t : parts.triangles) triangles.insert(triangles.end(), t.begin(), t.end());
            const mp::aam::TextureImages images = mp::aam::textureImages(aam);
            const std::vector<uint8_t> background = mp::aam::toRgba(aam.background());

            val texture = val::object();
            texture.set("width", images.width);
            texture.set("height", images.height);
            texture.set("texCoords", float32ArrayCopy(aam.warp().frameShape().data(), size_t(2 * points)));
            texture.set("mean", typedArrayCopy("Uint8Array", images.mean.data(), images.mean.size()));
            texture.set("basis", typedArrayCopy("Int8Array", images.basis.data(), images.basis.size()));
            texture.set("basisScale", float32ArrayCopy(images.basisScale.data(), images.basisScale.size()));
            val bg = val::object();
            bg.set("width", aam.background().width);
            bg.set("height", aam.background().height);
            bg.set("rgba", typedArrayCopy("Uint8Array", background.data(), background.size()));

            val out = val::object();
            out.set("frameWidth", aam.frameWidth());
            out.set("frameHeight", aam.frameHeight());
            out.set("pointCount", points);
            out.set("paramCount", P);
            out.set("meanShape", float32ArrayCopy(aam.meanShape().data(), size_t(2 * points)));
            out.set("shapeBasis", float32ArrayCopy(shapeBasis.data(), size_t(shapeBasis.size())));
            out.set("triangles", typedArrayCopy("Uint32Array", triangles.data(), triangles.size()));
            out.set("texture", texture);
            out.set("background", bg);
            if (parts.interior) out.set("interior", interiorAppearance(*parts.interior));
            return out;
        });
    }

    // The exemplars the mouth interior blends for these landmarks (2 x 68
    // floats): { index: Int32Array(3), weight: Float32Array(3) }, or null
    // without an interior; the reference for the renderer's own choice.
    val interiorBlend(const val& landmarks) const {
        return rethrowAsJsError([&]() -> val {
            const auto& interior = model_->drawn().interior();
            if (!interior) return val::null();
            std::vector<float> lm;
            copyFromJs(landmarks, "Float32Array", "interiorBlend: landmarks", lm);
            std::array<int, mp::aam::MouthInterior::kBlend> index{};
            std::array<float, mp::aam::MouthInterior::kBlend> weight{};
            interior->choose(Eigen::Map<const Eigen::VectorXf>(lm.data(), Eigen::Index(lm.size())), index, weight);
            val out = val::object();
            out.set("index", typedArrayCopy("Int32Array", index.data(), index.size()));
            out.set("weight", float32ArrayCopy(weight.data(), weight.size()));
            return out;
        });
    }

    // The AAM's own texture of `params` (RGB over the texture pixels, then the
    // raster index of each texture pixel): the reference a GPU renderer's
    // reconstruction is checked against.
    val textureFromParams(const val& params) const {
        return rethrowAsJsError([&] {
            std::vector<float> c;
            copyFromJs(params, "Float32Array", "textureFromParams: params", c);
            const Eigen::VectorXf t = model_->drawn().textureFromParams(Eigen::Map<const Eigen::VectorXf>(c.data(), c.size()));
            const std::vector<int>& pixels = model_->drawn().warp().pixels();
            val out = val::object();
            out.set("rgb", float32ArrayCopy(t.data(), size_t(t.size())));
            out.set("pixels", typedArrayCopy("Int32Array", pixels.data(), pixels.size()));
            return out;
        });
    }

    const std::shared_ptr<const mp::synth::Model>& shared() const { return model_; }

private:
    std::shared_ptr<const mp::synth::Model> model_;
};

// Live synthesis: push() Float32 PCM at the rate given at construction, in
// chunks of any size; each call returns the frames it completed as one batch
// { first, count, params: Float32Array(count x P), landmarks: (count x 2L),
// variance: (count)[, mouthOpen, blendshapes, visemes] }, or null if none, so a 128-sample AudioWorklet quantum
// costs one call.
class SynthStream {
public:
    // The stream is made before the model is shared, so a constructor that
    // throws (a bad rate) leaves no reference behind to keep the model alive.
    SynthStream(const Model& model, double sampleRate)
        : stream_(rethrowAsJsError([&] {
              return std::make_unique<mp::synth::StreamingSynthesizer>(*model.shared(), sampleRate);
          })),
          model_(model.shared()),
          collect_([this](const mp::synth::StreamFrame& f) {
              if (variance_.empty()) first_ = f.index;
              params_.insert(params_.end(), f.params, f.params + model_->paramCount());
              landmarks_.insert(landmarks_.end(), f.landmarks, f.landmarks + 2 * model_->landmarkCount());
              variance_.push_back(f.variance);
              if (f.avatar) avatar_.add(*f.avatar);
          }) {}

    ~SynthStream() { stream_.reset(); }  // before the model it refers to

    val push(const val& pcm) {
        return rethrowAsJsError([&] {
            copyFromJs(pcm, "Float32Array", "SynthStream.push: pcm", input_);
            startBatch();
            stream_->push(input_.data(), input_.size(), collect_);
            return batch();
        });
    }

    val finish() {
        return rethrowAsJsError([&] {
            startBatch();
            stream_->finish(collect_);
            return batch();
        });
    }

    double latencySeconds() const { return stream_->latencySeconds(); }
    int framesEmitted() const { return stream_->framesEmitted(); }
    double warp() const { return stream_->warp(); }

private:
    void startBatch() {
        params_.clear();
        landmarks_.clear();
        variance_.clear();
        avatar_.clear();
        first_ = stream_->framesEmitted();
    }
    // null when the call completed no frame (most 128-sample pushes): no
    // arrays to make for nothing.
    val batch() const {
        if (variance_.empty()) return val::null();
        val out = val::object();
        out.set("first", first_);
        out.set("count", int(variance_.size()));
        out.set("params", float32ArrayCopy(params_.data(), params_.size()));
        out.set("landmarks", float32ArrayCopy(landmarks_.data(), landmarks_.size()));
        out.set("variance", float32ArrayCopy(variance_.data(), variance_.size()));
        if (!avatar_.mouthOpen.empty()) avatar_.setOn(out);
        return out;
    }

    std::unique_ptr<mp::synth::StreamingSynthesizer> stream_;
    std::shared_ptr<const mp::synth::Model> model_;
    mp::synth::FrameCallback collect_;
    // Reused so a push allocates nothing once warm.
    std::vector<float> input_, params_, landmarks_, variance_;
    AvatarBatch avatar_;
    int first_ = 0;
};

}  // namespace

EMSCRIPTEN_BINDINGS(mouthpiece) {
    emscripten::function("inspectContainer", &inspectContainer);
    emscripten::function("computeMfcc", &computeMfcc);
    emscripten::function("avatarChannelNames", &avatarChannelNames);
    emscripten::class_<MfccStream>("MfccStream")
        .constructor<std::string, double>()
        .function("push", &MfccStream::push)
        .function("finish", &MfccStream::finish)
        .property("dim", &MfccStream::dim)
        .property("framesEmitted", &MfccStream::framesEmitted)
        .property("framePeriodSeconds", &MfccStream::framePeriodSeconds);
    emscripten::class_<Model>("Model")
        .constructor<val>()
        .constructor<val, val>()
        .property("paramCount", &Model::paramCount)
        .property("landmarkCount", &Model::landmarkCount)
        .property("fps", &Model::fps)
        .function("info", &Model::info)
        .function("synthesize", &Model::synthesize)
        .function("hasAvatar", &Model::hasAvatar)
        .function("appearance", &Model::appearance)
        .function("interiorBlend", &Model::interiorBlend)
        .function("textureFromParams", &Model::textureFromParams);
    emscripten::class_<SynthStream>("SynthStream")
        .constructor<const Model&, double>()
        .function("push", &SynthStream::push)
        .function("finish", &SynthStream::finish)
        .property("latencySeconds", &SynthStream::latencySeconds)
        .property("framesEmitted", &SynthStream::framesEmitted)
        .property("warp", &SynthStream::warp);
}
