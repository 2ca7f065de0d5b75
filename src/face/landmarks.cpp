#include "face/landmarks.hpp"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "host/progress.hpp"
#include "io/corpus.hpp"
#include "media/video_reader.hpp"

namespace mp::face {

namespace {

using Gray = dlib::array2d<unsigned char>;

// dlib's own RGB -> grey rule (the channel mean), which is also what its
// shape predictor would compute from an RGB image.
void toGray(const media::RgbFrame& f, Gray& out) {
    out.set_size(f.height, f.width);
    const uint8_t* p = f.rgb.data();
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x, p += 3) out[y][x] = static_cast<unsigned char>((unsigned(p[0]) + p[1] + p[2]) / 3);
}

std::shared_ptr<const dlib::shape_predictor> loadPredictor(const std::string& path) {
    static std::mutex mu;
    static std::map<std::string, std::shared_ptr<const dlib::shape_predictor>> cache;
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = cache.find(path); it != cache.end()) return it->second;
    if (FILE* f = std::fopen(path.c_str(), "rb")) {
        std::fclose(f);
    } else {
        throw std::runtime_error("dlib landmark model '" + path +
                                 "' not found (install libdlib-data or set MOUTHPIECE_DLIB_MODEL)");
    }
    auto sp = std::make_shared<dlib::shape_predictor>();
    try {
        dlib::deserialize(path) >> *sp;
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot load dlib landmark model '" + path + "': " + e.what());
    }
    if (sp->num_parts() != unsigned(io::kLandmarkPoints))
        throw std::runtime_error("dlib model '" + path + "' has " + std::to_string(sp->num_parts()) +
                                 " points, expected " + std::to_string(io::kLandmarkPoints));
    return cache[path] = sp;
}

long centreDistance2(const dlib::rectangle& a, const dlib::rectangle& b) {
    const dlib::point d = dlib::center(a) - dlib::center(b);
    return d.x() * d.x() + d.y() * d.y();
}

// The face to follow among several: the one nearest the previous box, else the largest.
std::optional<dlib::rectangle> pick(const std::vector<dlib::rectangle>& found, const dlib::rectangle* previous) {
    if (found.empty()) return std::nullopt;
    size_t best = 0;
    for (size_t i = 1; i < found.size(); ++i) {
        const bool better = previous ? centreDistance2(found[i], *previous) < centreDistance2(found[best], *previous)
                                     : found[i].area() > found[best].area();
        if (better) best = i;
    }
    return found[best];
}

}  // namespace

std::string dlibModelPath() {
    if (const char* s = std::getenv("MOUTHPIECE_DLIB_MODEL"); s && *s) return s;
    return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

long LandmarkTrack::count(FrameStatus s) const {
    long n = 0;
    for (FrameStatus x : status) n += x == s;
    return n;
}

struct FaceTracker::Impl {
    TrackerOptions options;
    dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    std::shared_ptr<const dlib::shape_predictor> predictor;

    std::optional<dlib::rectangle> detect(const Gray& img, const dlib::rectangle* previous) {
        if (previous && options.searchNearPrevious) {
            // Window: the previous box grown by half its size on each side,
            // its corner on the detector's 8-pixel HOG cell grid so that the
            // finest pyramid level sees the same cells as a full-frame scan.
            dlib::rectangle w = dlib::grow_rect(*previous, long(previous->width() / 2), long(previous->height() / 2))
                                    .intersect(dlib::get_rect(img));
            w.left() &= ~7L;
            w.top() &= ~7L;
            if (!w.is_empty()) {
                const auto sub = dlib::sub_image(img, w);
                std::vector<dlib::rectangle> found = detector(sub);
                for (auto& r : found) r = dlib::translate_rect(r, w.tl_corner());
                if (auto r = pick(found, previous)) return r;
            }
        }
        return pick(detector(img), previous);
    }

    // Writes the frame's 2 x 68 coordinates to `out`.
    void fit(const Gray& img, const dlib::rectangle& box, float* out) const {
        const dlib::full_object_detection shape = (*predictor)(img, box);
        for (unsigned i = 0; i < shape.num_parts(); ++i) {
            out[2 * i] = float(shape.part(i).x());
            out[2 * i + 1] = float(shape.part(i).y());
        }
    }
};

FaceTracker::FaceTracker(TrackerOptions options, const std::string& modelPath) : impl_(std::make_unique<Impl>()) {
    impl_->options = options;
    impl_->predictor = loadPredictor(modelPath);
}

FaceTracker::~FaceTracker() = default;
FaceTracker::FaceTracker(FaceTracker&&) noexcept = default;

LandmarkTrack FaceTracker::track(const std::string& videoPath, Progress* progress) {
    media::VideoReader video(videoPath);
    LandmarkTrack track;
    track.width = video.info().width;
    track.height = video.info().height;
    track.fps = video.info().fps;
    constexpr int kCols = 2 * io::kLandmarkPoints;
    std::vector<float> points;  // row-major [T, kCols], grown per frame: T is known only at the end
    auto row = [&](long t) { return points.data() + t * kCols; };
    const int reuse = impl_->options.maxBoxReuse;

    // Frames without a detection wait here (at most `reuse` of them) for a
    // later detection whose box they can borrow.
    struct Pending {
        long t;
        Gray img;
    };
    std::deque<Pending> pending;
    std::optional<dlib::rectangle> lastBox;
    long lastDetected = -1;
    auto note = [&](long t, long from) {
        track.notes.push_back("frame " + std::to_string(t) + ": no detection, reused box of frame " +
                              std::to_string(from));
    };

    media::RgbFrame frame;
    Gray img;
    for (long t = 0; video.next(frame); ++t) {
        if (progress) progress->advance();
        toGray(frame, img);
        points.resize(size_t(t + 1) * kCols, std::numeric_limits<float>::quiet_NaN());
        track.status.push_back(FrameStatus::NoFace);
        // A pending frame too far back for any later detection stays NoFace.
        while (!pending.empty() && t - pending.front().t > reuse) pending.pop_front();

        const auto box = impl_->detect(img, lastBox ? &*lastBox : nullptr);
        if (box) {
            impl_->fit(img, *box, row(t));
            track.status[t] = FrameStatus::Detected;
            for (const auto& p : pending) {
                impl_->fit(p.img, *box, row(p.t));
                track.status[p.t] = FrameStatus::ReusedBox;
                note(p.t, t);
            }
            pending.clear();
            lastBox = box;
            lastDetected = t;
        } else if (lastBox && t - lastDetected <= reuse) {
            impl_->fit(img, *lastBox, row(t));
            track.status[t] = FrameStatus::ReusedBox;
            note(t, lastDetected);
        } else if (reuse > 0) {
            pending.push_back({t, Gray()});
            dlib::swap(pending.back().img, img);
        }
    }
    track.points = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, kCols, Eigen::RowMajor>>(
        points.data(), track.frames(), kCols);
    return track;
}

std::vector<Eigen::VectorXf> FaceTracker::facesIn(const aam::Image& image) {
    Gray img(image.height, image.width);
    const uint8_t* p = image.rgb.data();
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x, p += 3) img[y][x] = static_cast<unsigned char>((unsigned(p[0]) + p[1] + p[2]) / 3);
    // A small image is searched at twice its size (dlib's detector takes no
    // upsampling count: its second argument is an offset to its threshold).
    constexpr long kSmall = 800;  // pixels on the long side
    std::vector<dlib::rectangle> boxes;
    if (std::max(image.width, image.height) < kSmall) {
        Gray up;
        const dlib::pyramid_down<2> down;
        dlib::pyramid_up(img, up, down);
        for (const auto& r : impl_->detector(up)) boxes.push_back(down.rect_down(r));
    } else {
        boxes = impl_->detector(img);
    }
    std::sort(boxes.begin(), boxes.end(), [](const auto& a, const auto& b) { return a.area() > b.area(); });
    std::vector<Eigen::VectorXf> faces;
    for (const auto& box : boxes) {
        faces.emplace_back(2 * io::kLandmarkPoints);
        impl_->fit(img, box, faces.back().data());
    }
    return faces;
}

}  // namespace mp::face
