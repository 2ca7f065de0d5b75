// Your own face, measured (issue 14's must-show): self-reenactment on clips
// of people the model never saw. Per clip, a face is made from the clip (its
// video: the frame with the lips most nearly closed; or one middle frame as
// a photo), driven by the clip's own audio with the model, and compared with
// the person's real frames: the mouth-opening correlation of the drawn shape
// with the tracked mouth (beside the audio's energy envelope), and PSNR and
// SSIM of the synthesised face texture against the real frame's, both in the
// face's texture frame (the real frame sampled under its tracked landmarks),
// so head motion, which the model does not predict, is left out.
// With --grid, the faces of the first clips and the middle frame of the
// last as a photo, driven by one sentence, as an image grid.
//
//   bench_face MODEL CLIP.mpg... [--grid OUT.png --audio SENTENCE]
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "aam/image.hpp"
#include "eval/metrics.hpp"
#include "face/face_builder.hpp"
#include "io/atomic_file.hpp"
#include "media/audio_file.hpp"
#include "media/video_reader.hpp"
#include "synth/face.hpp"
#include "synth/synthesizer.hpp"

using namespace mp;

namespace {

aam::Image toImage(const media::RgbFrame& f) {
    aam::Image img(f.width, f.height);
    img.rgb = f.rgb;
    return img;
}

// A texture (RGB over the warp's pixels) as an image of the warp's raster, and its mask.
aam::Image textureImage(const aam::PiecewiseAffineWarp& warp, const Eigen::VectorXf& t, std::vector<uint8_t>& mask) {
    aam::Image img(warp.width(), warp.height());
    mask.assign(size_t(warp.width()) * warp.height(), 0);
    for (int i = 0; i < warp.pixelCount(); ++i) {
        const int p = warp.pixels()[i];
        mask[size_t(p)] = 1;
        for (int c = 0; c < 3; ++c) img.rgb[3 * size_t(p) + c] = uint8_t(std::clamp(std::lround(t[3 * i + c]), 0L, 255L));
    }
    return img;
}

// The audio's level (dB RMS) over 40 ms around each video frame's centre.
Eigen::VectorXd energyEnvelope(const media::AudioData& a, long frames, double fps) {
    Eigen::VectorXd e(frames);
    const long half = long(0.02 * a.sampleRate);
    for (long t = 0; t < frames; ++t) {
        const long c = long((t + 0.5) / fps * a.sampleRate);
        double s = 0;
        long n = 0;
        for (long i = std::max(0L, c - half); i < std::min(long(a.samples.size()), c + half); ++i, ++n)
            s += double(a.samples[size_t(i)]) * a.samples[size_t(i)];
        e[t] = 10 * std::log10(s / std::max(1L, n) + 1e-10);
    }
    return e;
}

struct Scores {
    double r = 0, psnr = 0, ssim = 0;
};

Scores reenact(const synth::Model& base, const synth::Face& face, const std::string& clip,
               const face::LandmarkTrack& track, const media::AudioData& audio) {
    synth::Model m = base;
    synth::attachFace(m, face);
    const synth::SynthResult r = synth::synthesize(m, audio.samples.data(), audio.samples.size(), audio.sampleRate);
    const long T = std::min<long>(track.frames(), r.frames() / 4);
    Eigen::MatrixXf drawn(T, r.landmarks.cols());
    for (long t = 0; t < T; ++t) drawn.row(t) = r.landmarks.row(4 * t + 2);
    Scores s;
    s.r = eval::pearson(eval::mouthOpening(drawn.cast<double>()), eval::mouthOpening(track.points.topRows(T).cast<double>()));
    media::VideoReader video(clip);
    media::RgbFrame f;
    const aam::PiecewiseAffineWarp& warp = m.drawn().warp();
    Eigen::VectorXf real(warp.textureSize());
    long n = 0;
    for (long t = 0; t < T && video.next(f); ++t) {
        if (!track.points.row(t).allFinite()) continue;
        warp.sample(toImage(f), track.points.row(t).transpose(), real.data());
        std::vector<uint8_t> mask;
        const aam::Image a = textureImage(warp, real, mask);
        const aam::Image b = textureImage(warp, m.drawn().textureFromParams(Eigen::VectorXf(r.params.row(4 * t + 2).transpose())), mask);
        s.psnr += aam::psnr(a, b, mask);
        s.ssim += aam::ssim(a, b, mask);
        ++n;
    }
    s.psnr /= double(std::max(1L, n));
    s.ssim /= double(std::max(1L, n));
    return s;
}

std::string stem(const std::string& path) {
    const size_t slash = path.find_last_of('/') + 1;
    return path.substr(slash, path.find_last_of('.') - slash);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> clips;
    std::string gridPath, sentence;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--grid" && i + 1 < argc) gridPath = argv[++i];
        else if (a == "--audio" && i + 1 < argc) sentence = argv[++i];
        else clips.push_back(a);
    }
    if (argc < 3 || clips.empty() || gridPath.empty() != sentence.empty()) {
        std::fprintf(stderr, "usage: bench_face MODEL CLIP.mpg... [--grid OUT.png --audio SENTENCE]\n");
        return 2;
    }
    const synth::Model model = synth::Model::load(argv[1]);
    face::FaceTracker tracker;
    std::printf("%-8s %8s %6s %7s %6s   %6s %7s %6s\n", "clip", "energy r", "video r", "PSNR", "SSIM", "photo r", "PSNR",
                "SSIM");
    Scores meanV, meanP;
    double meanE = 0;
    std::vector<synth::Face> faces;
    for (const std::string& clip : clips) {
        const face::LandmarkTrack track = tracker.track(clip);
        const media::AudioData audio = media::readAudio(clip);
        face::FaceReport report;
        const synth::Face fromVideo = face::faceFromVideo(clip, tracker, report);
        const synth::Face fromPhoto =
            face::faceFromPhoto(toImage(media::readFrame(clip, track.frames() / 2)), tracker, report);
        const Scores v = reenact(model, fromVideo, clip, track, audio), p = reenact(model, fromPhoto, clip, track, audio);
        const double e = eval::pearson(energyEnvelope(audio, track.frames(), track.fps),
                                       eval::mouthOpening(track.points.cast<double>()));
        std::printf("%-8s %8.3f %6.3f %7.2f %6.3f   %6.3f %7.2f %6.3f\n", stem(clip).c_str(), e, v.r, v.psnr, v.ssim,
                    p.r, p.psnr, p.ssim);
        meanE += e / double(clips.size());
        for (auto [mean, s] : {std::pair{&meanV, v}, std::pair{&meanP, p}}) {
            mean->r += s.r / double(clips.size());
            mean->psnr += s.psnr / double(clips.size());
            mean->ssim += s.ssim / double(clips.size());
        }
        faces.push_back(clip == clips.back() ? fromPhoto : fromVideo);
    }
    std::printf("%-8s %8.3f %6.3f %7.2f %6.3f   %6.3f %7.2f %6.3f\n", "mean", meanE, meanV.r, meanV.psnr, meanV.ssim,
                meanP.r, meanP.psnr, meanP.ssim);

    if (!gridPath.empty()) {
        // Rows: the first three clips' faces and the last clip's middle frame as a photo; columns: 8 moments.
        std::vector<const synth::Face*> rows;
        for (size_t i = 0; i < std::min<size_t>(3, faces.size() - 1); ++i) rows.push_back(&faces[i]);
        rows.push_back(&faces.back());
        const media::AudioData audio = media::readAudio(sentence);
        std::vector<aam::Image> cells;
        for (const synth::Face* f : rows) {
            synth::Model m = model;
            synth::attachFace(m, *f);
            const synth::SynthResult r = synth::synthesize(m, audio.samples.data(), audio.samples.size(), audio.sampleRate);
            for (int k = 0; k < 8; ++k) {
                const long t = long(r.frames() * (0.15 + 0.7 * k / 7.0));
                cells.push_back(aam::resized(m.drawn().render(r.params.row(t).transpose()), 200, 212));
            }
        }
        const aam::Image grid = aam::tile(cells, 8);
        const std::vector<uint8_t> png = aam::encodePng(grid);
        io::writeFileAtomic(gridPath, png.data(), png.size());
        std::fprintf(stderr, "grid: %zu faces x 8 moments of %s -> %s\n", rows.size(), stem(sentence).c_str(), gridPath.c_str());
    }
    return 0;
}
