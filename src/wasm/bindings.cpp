// Embind bindings: the JS face of mp_core. Only marshalling lives here (JS
// values in, C++ calls, JS values out); all behaviour is in the core modules.
#include <emscripten/bind.h>
#include <emscripten/emscripten.h>
#include <emscripten/val.h>

#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "audio/mfcc.hpp"
#include "io/container.hpp"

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

// A JS-owned copy of `n` values at `p` (a view alone would be detached when
// WASM memory grows).
val float32ArrayCopy(const float* p, size_t n) {
    return val::global("Float32Array").new_(val(emscripten::typed_memory_view(n, p)));
}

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
// mono buffer; `preset` is an MfccConfig preset name ("kaldi" or "model").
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

}  // namespace

EMSCRIPTEN_BINDINGS(mouthpiece) {
    emscripten::function("inspectContainer", &inspectContainer);
    emscripten::function("computeMfcc", &computeMfcc);
    emscripten::class_<MfccStream>("MfccStream")
        .constructor<std::string, double>()
        .function("push", &MfccStream::push)
        .function("finish", &MfccStream::finish)
        .property("dim", &MfccStream::dim)
        .property("framesEmitted", &MfccStream::framesEmitted)
        .property("framePeriodSeconds", &MfccStream::framePeriodSeconds);
}
