// Your own face, measured (issue 14's must-show): self-reenactment on clips
// of people the model never saw. Per clip, faces are made from the clip's
// first half only: from that video (the frame with the lips most nearly
// closed, and the person's own mouth from its frames), the same without the
// own mouth (the model's mouth, colour-matched), and from one of its frames
// as a photo. Each is driven by the clip's own audio with the model and
// compared with the person's real frames of the second half, which no face
// saw: the mouth-opening correlation of the drawn shape with the tracked
// mouth (beside the audio's energy envelope), and PSNR and SSIM of the
// synthesised face texture against the real frame's over the face and over
// the mouth region, in the face's texture frame (the real frame sampled
// under its tracked landmarks), so head motion, which the model does not
// predict, is left out.
// With --grid, the faces of the first clips and a frame of the last as a
// photo, driven by one sentence, as an image grid. With --own, the model's
// own face instead, on whole clips of its own speaker (the held-out ones),
// with the drawn mouth's fine detail against the real mouth's: how sharp the
// shipped face is when it talks.
//
//   bench_face MODEL CLIP.mpg... [--grid OUT.png --audio SENTENCE]
//   bench_face MODEL --own CLIP.mpg...
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "aam/image.hpp"
#include "aam/mouth_interior.hpp"
#include "eval/metrics.hpp"
#include "face/corpus_aam.hpp"
#include "face/face_builder.hpp"
#include "io/atomic_file.hpp"
#include "media/audio_file.hpp"
#include "media/subprocess.hpp"
#include "media/video_reader.hpp"
#include "synth/face.hpp"
#include "synth/synthesizer.hpp"

using namespace mp;

namespace {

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
    double r = 0, psnr = 0, ssim = 0, mouthPsnr = 0, mouthSsim = 0;
    double mouthDetail = 0;  // the drawn mouth region's detail over the real one's (1: as sharp)
    // Inside the lips (the canonical interior raster, frames whose real mouth is open), drawn
    // with the model's mouth interior and without it (the AAM texture's own): PSNR and detail ratio.
    std::array<double, 2> interiorPsnr{}, interiorDetail{};
    void add(const Scores& o, double w) {
        r += w * o.r, psnr += w * o.psnr, ssim += w * o.ssim, mouthPsnr += w * o.mouthPsnr, mouthSsim += w * o.mouthSsim;
        mouthDetail += w * o.mouthDetail;
        for (int k = 0; k < 2; ++k) interiorPsnr[k] += w * o.interiorPsnr[k], interiorDetail[k] += w * o.interiorDetail[k];
    }
};

// The texture raster's pixels within half a mouth width of the outer lips' box.
std::vector<uint8_t> mouthRegion(const aam::PiecewiseAffineWarp& warp, const std::vector<uint8_t>& face) {
    const aam::Shape& s = warp.frameShape();
    float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
    for (int i = 48; i < 60; ++i)
        x0 = std::min(x0, s[2 * i]), x1 = std::max(x1, s[2 * i]), y0 = std::min(y0, s[2 * i + 1]), y1 = std::max(y1, s[2 * i + 1]);
    const float m = 0.5f * (x1 - x0);
    std::vector<uint8_t> mask(face.size(), 0);
    for (int y = 0; y < warp.height(); ++y)
        for (int x = 0; x < warp.width(); ++x) {
            const size_t i = size_t(y) * warp.width() + x;
            mask[i] = face[i] && x >= x0 - m && x <= x1 + m && y >= y0 - m && y <= y1 + m;
        }
    return mask;
}

std::string stem(const std::string& path) {
    const size_t slash = path.find_last_of('/') + 1;
    return path.substr(slash, path.find_last_of('.') - slash);
}

// Mean squared Laplacian of the luma over the pixels of `mask` whose four
// neighbours are in it too: how much fine detail (teeth, lip edges) a texture has.
double detail(const aam::Image& img, const std::vector<uint8_t>& mask) {
    const auto luma = [&](int x, int y) {
        const uint8_t* p = &img.rgb[3 * (size_t(y) * img.width + x)];
        return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    };
    const auto in = [&](int x, int y) { return mask[size_t(y) * img.width + x] != 0; };
    double sum = 0;
    long n = 0;
    for (int y = 1; y + 1 < img.height; ++y)
        for (int x = 1; x + 1 < img.width; ++x) {
            if (!in(x, y) || !in(x - 1, y) || !in(x + 1, y) || !in(x, y - 1) || !in(x, y + 1)) continue;
            const double l = luma(x - 1, y) + luma(x + 1, y) + luma(x, y - 1) + luma(x, y + 1) - 4 * luma(x, y);
            sum += l * l, ++n;
        }
    return n ? sum / double(n) : 0;
}

// Scores of the synthesis `r` on model `m`'s drawn face against the clip's
// real frames from `first` on (`track` its landmarks).
Scores score(const synth::Model& m, const synth::SynthResult& r, const std::string& clip, const face::LandmarkTrack& track,
             long first) {
    const long T = std::min<long>(track.frames(), r.frames() / 4);
    std::vector<long> tracked;  // the video frames from `first` on with a face found
    for (long t = first; t < T; ++t)
        if (track.points.row(t).allFinite()) tracked.push_back(t);
    Eigen::MatrixXf drawn(tracked.size(), r.landmarks.cols()), real(tracked.size(), track.points.cols());
    for (size_t i = 0; i < tracked.size(); ++i)
        drawn.row(i) = r.landmarks.row(4 * tracked[i] + 2), real.row(i) = track.points.row(tracked[i]);
    Scores s;
    s.r = eval::pearson(eval::mouthOpening(drawn.cast<double>()), eval::mouthOpening(real.cast<double>()));
    media::VideoReader video(clip);
    media::RgbFrame f;
    const aam::PiecewiseAffineWarp& warp = m.drawn().warp();
    Eigen::VectorXf texture(warp.textureSize());
    long n = 0, open = 0;
    double realDetail = 0, drawnDetail = 0;
    aam::AamModel withoutInterior = m.drawn();
    withoutInterior.setInterior(std::nullopt);
    const aam::PiecewiseAffineWarp& inner = aam::MouthInterior::canonicalWarp();
    double interiorReal = 0;
    std::array<double, 2> interiorDrawn{};
    for (long t = 0; t < T && video.next(f); ++t) {
        if (t < first || !track.points.row(t).allFinite()) continue;
        const aam::Image frame = face::frameImage(f);
        const aam::Shape realShape = track.points.row(t).transpose();
        // Inner lips parted by 3 pixels or more (62 over 66): there is an interior to see.
        if (std::abs(realShape[2 * 66 + 1] - realShape[2 * 62 + 1]) >= 3) {
            std::vector<uint8_t> innerMask;
            const aam::Image a = textureImage(inner, aam::MouthInterior::sample(frame, realShape, {}).texture, innerMask);
            interiorReal += detail(a, innerMask);
            const Eigen::VectorXf c = r.params.row(4 * t + 2).transpose();
            const aam::Shape drawnShape = r.landmarks.row(4 * t + 2).transpose();
            for (int k = 0; k < 2; ++k) {
                const aam::Image face = (k == 0 ? m.drawn() : withoutInterior).render(c);
                const aam::Image b = textureImage(inner, aam::MouthInterior::sample(face, drawnShape, {}).texture, innerMask);
                s.interiorPsnr[size_t(k)] += aam::psnr(a, b, innerMask);
                interiorDrawn[size_t(k)] += detail(b, innerMask);
            }
            ++open;
        }
        warp.sample(frame, realShape, texture.data());
        std::vector<uint8_t> mask;
        const aam::Image a = textureImage(warp, texture, mask);
        const aam::Image b = textureImage(warp, m.drawn().textureFromParams(Eigen::VectorXf(r.params.row(4 * t + 2).transpose())), mask);
        const std::vector<uint8_t> mouth = mouthRegion(warp, mask);
        s.psnr += aam::psnr(a, b, mask);
        s.ssim += aam::ssim(a, b, mask);
        s.mouthPsnr += aam::psnr(a, b, mouth);
        s.mouthSsim += aam::ssim(a, b, mouth);
        realDetail += detail(a, mouth), drawnDetail += detail(b, mouth);
        ++n;
    }
    for (double* v : {&s.psnr, &s.ssim, &s.mouthPsnr, &s.mouthSsim}) *v /= double(std::max(1L, n));
    s.mouthDetail = realDetail > 0 ? drawnDetail / realDetail : 0;
    for (size_t k = 0; k < 2; ++k) {
        s.interiorPsnr[k] /= double(std::max(1L, open));
        s.interiorDetail[k] = interiorReal > 0 ? interiorDrawn[k] / interiorReal : 0;
    }
    return s;
}

// Scores of `face` driven by the clip's audio, over the video frames from `first` on.
Scores reenact(const synth::Model& base, const synth::Face& face, const std::string& clip,
               const face::LandmarkTrack& track, const media::AudioData& audio, long first) {
    synth::Model m = base;
    synth::attachFace(m, face);
    return score(m, synth::synthesize(m, audio.samples.data(), audio.samples.size(), audio.sampleRate), clip, track, first);
}

// The clip's first `seconds` as a video of its own (the faces' only source).
std::string firstPart(const std::string& clip, double seconds, const std::string& dir) {
    const std::string out = dir + "/" + stem(clip) + "-first.mkv";
    media::runCapture({"ffmpeg", "-v", "error", "-y", "-nostdin", "-i", clip, "-t", std::to_string(seconds), "-an", "-c:v",
                       "ffv1", out}, "cutting " + clip);
    return out;
}

// The model's own face driven by each clip's audio, scored over the whole clip.
int ownFace(const synth::Model& model, const std::vector<std::string>& clips, face::FaceTracker& tracker) {
    std::printf("the model's own face, whole clips; inside the lips with the mouth interior and without (the texture's)\n"
                "%-8s %5s %5s %5s %5s %5s %6s %6s %6s %6s %6s\n", "clip", "r", "PSNR", "SSIM", "mPSNR", "mSSIM", "detail",
                "iPSNR", "iDet", "iPSNR-", "iDet-");
    const auto row = [](const std::string& name, const Scores& s) {
        std::printf("%-8s %5.3f %5.2f %5.3f %5.2f %5.3f %6.3f %6.2f %6.3f %6.2f %6.3f\n", name.c_str(), s.r, s.psnr, s.ssim,
                    s.mouthPsnr, s.mouthSsim, s.mouthDetail, s.interiorPsnr[0], s.interiorDetail[0], s.interiorPsnr[1],
                    s.interiorDetail[1]);
    };
    Scores mean;
    for (const std::string& clip : clips) {
        const media::AudioData audio = media::readAudio(clip);
        const Scores s = score(model, synth::synthesize(model, audio.samples.data(), audio.samples.size(), audio.sampleRate),
                               clip, tracker.track(clip), 0);
        row(stem(clip), s);
        mean.add(s, 1.0 / double(clips.size()));
    }
    row("mean", mean);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> clips;
    std::string gridPath, sentence;
    bool own = false;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--own") own = true;
        else if (a == "--grid" && i + 1 < argc) gridPath = argv[++i];
        else if (a == "--audio" && i + 1 < argc) sentence = argv[++i];
        else clips.push_back(a);
    }
    if (argc < 3 || clips.empty() || gridPath.empty() != sentence.empty() || (own && !gridPath.empty())) {
        std::fprintf(stderr, "usage: bench_face MODEL CLIP.mpg... [--grid OUT.png --audio SENTENCE]\n"
                             "       bench_face MODEL --own CLIP.mpg...\n");
        return 2;
    }
    const synth::Model model = synth::Model::load(argv[1]);
    face::FaceTracker tracker;
    if (own) return ownFace(model, clips, tracker);
    const std::string tmp = std::filesystem::temp_directory_path() / ("bench_face." + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp);
    const char* kinds[] = {"video, own mouth", "video, model's mouth", "a frame as a photo"};
    std::printf("second halves of the clips; faces made from the first halves\n");
    std::printf("%-8s %8s | %-28s | %-28s | %-28s\n", "", "", kinds[0], kinds[1], kinds[2]);
    std::printf("%-8s %8s", "clip", "energy r");
    for (int k = 0; k < 3; ++k) std::printf(" | %5s %5s %5s %5s %5s", "r", "PSNR", "SSIM", "mPSNR", "mSSIM");
    std::printf("\n");
    std::array<Scores, 3> mean{};
    double meanE = 0;
    std::vector<synth::Face> faces;
    for (const std::string& clip : clips) {
        const face::LandmarkTrack track = tracker.track(clip);
        const media::AudioData audio = media::readAudio(clip);
        const long half = track.frames() / 2;
        face::FaceReport report;
        // Each face as its file keeps it (the mouth frames as JPEG).
        const auto asSaved = [](const synth::Face& f) {
            const std::vector<uint8_t> bytes = f.serialize();
            return synth::Face::fromBytes(bytes.data(), bytes.size());
        };
        const synth::Face own = asSaved(face::faceFromVideo(firstPart(clip, half / track.fps, tmp), tracker, report));
        synth::Face modelMouth = own;
        modelMouth.mouthFrames.clear();
        const synth::Face photo = asSaved(face::faceFromPhoto(face::frameImage(media::readFrame(clip, half / 2)), tracker, report));
        const std::array<Scores, 3> s{reenact(model, own, clip, track, audio, half), reenact(model, modelMouth, clip, track, audio, half),
                                      reenact(model, photo, clip, track, audio, half)};
        const Eigen::VectorXd energy = energyEnvelope(audio, track.frames(), track.fps);
        const double e = eval::pearson(energy.tail(track.frames() - half),
                                       eval::mouthOpening(track.points.bottomRows(track.frames() - half).cast<double>()));
        std::printf("%-8s %8.3f", stem(clip).c_str(), e);
        for (const Scores& x : s) std::printf(" | %5.3f %5.2f %5.3f %5.2f %5.3f", x.r, x.psnr, x.ssim, x.mouthPsnr, x.mouthSsim);
        std::printf("\n");
        meanE += e / double(clips.size());
        for (int k = 0; k < 3; ++k) mean[size_t(k)].add(s[size_t(k)], 1.0 / double(clips.size()));
        faces.push_back(clip == clips.back() ? photo : own);
    }
    std::filesystem::remove_all(tmp);
    std::printf("%-8s %8.3f", "mean", meanE);
    for (const Scores& x : mean) std::printf(" | %5.3f %5.2f %5.3f %5.2f %5.3f", x.r, x.psnr, x.ssim, x.mouthPsnr, x.mouthSsim);
    std::printf("\n");
    std::printf("inside the lips (frames whose real lips part by 3 px or more), mean: PSNR and detail over the real "
                "interior's, with the face's mouth interior / without it (the texture's own)\n");
    for (int k = 0; k < 3; ++k)
        std::printf("  %-22s %6.2f dB %6.3f / %6.2f dB %6.3f\n", kinds[k], mean[size_t(k)].interiorPsnr[0],
                    mean[size_t(k)].interiorDetail[0], mean[size_t(k)].interiorPsnr[1], mean[size_t(k)].interiorDetail[1]);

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
