#include "aam/retarget.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

namespace mp::aam {

namespace {

// dlib's 68-point layout.
constexpr int kPoints = 68;
constexpr int kStableFirst = 17, kStableEnd = 48;  // brows, nose and eyes
constexpr int kMouthFirst = 48, kOuterLipEnd = 60;
constexpr int kLeftCorner = 48, kRightCorner = 54;

Shape points(const Shape& s, int first, int end) { return s.segment(2 * first, 2 * (end - first)); }

float distance(const Shape& s, int i, int j) { return std::hypot(s[2 * i] - s[2 * j], s[2 * i + 1] - s[2 * j + 1]); }

// Root mean square distance of the points from their centroid.
float spread(const Shape& s) {
    const Eigen::Vector2f c = centroid(s);
    const auto p = Eigen::Map<const Eigen::Matrix2Xf>(s.data(), 2, s.size() / 2);
    return std::sqrt((p.colwise() - c).squaredNorm() / float(p.cols()));
}

// Distance of (x, y) outside the polygon (0 inside).
float outsideDistance(const std::vector<Eigen::Vector2f>& poly, float x, float y) {
    bool in = false;
    float best = 1e30f;
    const Eigen::Vector2f p(x, y);
    for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const Eigen::Vector2f &a = poly[i], &b = poly[j];
        if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
        const Eigen::Vector2f ab = b - a;
        const float t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.f, 1.f);
        best = std::min(best, (a + t * ab - p).norm());
    }
    return in ? 0.f : best;
}

// Bilinear resampling of per-pixel values of the source's texture raster at
// the target raster's pixels (the same frame scaled by `scale`): four source
// texture pixels and weights per target pixel, neighbours outside the mesh
// left out (weight 0 when none is inside).
struct Resampler {
    std::vector<std::array<int, 4>> index;
    std::vector<std::array<float, 4>> weight;

    Resampler(const PiecewiseAffineWarp& from, const PiecewiseAffineWarp& to, float scale) {
        std::vector<int> at(size_t(from.width()) * from.height(), -1);
        for (int i = 0; i < from.pixelCount(); ++i) at[size_t(from.pixels()[i])] = i;
        index.resize(size_t(to.pixelCount()));
        weight.resize(size_t(to.pixelCount()));
        for (int i = 0; i < to.pixelCount(); ++i) {
            const int p = to.pixels()[i];
            const float x = float(p % to.width()) / scale, y = float(p / to.width()) / scale;
            const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
            const float fx = x - float(x0), fy = y - float(y0);
            const std::array<int, 4> xs{x0, x0 + 1, x0, x0 + 1}, ys{y0, y0, y0 + 1, y0 + 1};
            const std::array<float, 4> ws{(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
            float total = 0;
            for (int k = 0; k < 4; ++k) {
                const bool ok = xs[k] >= 0 && ys[k] >= 0 && xs[k] < from.width() && ys[k] < from.height();
                index[i][k] = ok ? at[size_t(ys[k]) * from.width() + xs[k]] : -1;
                weight[i][k] = index[i][k] >= 0 ? ws[k] : 0.f;
                total += weight[i][k];
            }
            for (float& w : weight[i]) w = total > 0 ? w / total : 0.f;
        }
    }

    // RGB columns of the source's texture (3 per source pixel) to the target's.
    Eigen::MatrixXf apply(const Eigen::MatrixXf& src) const {
        Eigen::MatrixXf out = Eigen::MatrixXf::Zero(3 * Eigen::Index(index.size()), src.cols());
        for (size_t i = 0; i < index.size(); ++i)
            for (int k = 0; k < 4; ++k)
                if (weight[i][k] > 0)
                    for (int c = 0; c < 3; ++c)
                        out.row(3 * Eigen::Index(i) + c) += weight[i][k] * src.row(3 * Eigen::Index(index[i][k]) + c);
        return out;
    }
};

// The mouth region's weight per texture pixel: 1 within half a mouth width of
// the outer lips, fading to 0 at a whole width.
std::vector<float> mouthMask(const PiecewiseAffineWarp& warp) {
    const Shape& frame = warp.frameShape();
    std::vector<Eigen::Vector2f> lips;
    for (int i = kMouthFirst; i < kOuterLipEnd; ++i) lips.emplace_back(frame[2 * i], frame[2 * i + 1]);
    const float width = distance(frame, kLeftCorner, kRightCorner);
    std::vector<float> mask(size_t(warp.pixelCount()));
    for (int i = 0; i < warp.pixelCount(); ++i) {
        const int p = warp.pixels()[i];
        const float d = outsideDistance(lips, float(p % warp.width()), float(p / warp.width())) / width;
        const float t = std::clamp((1.f - d) / 0.5f, 0.f, 1.f);
        mask[size_t(i)] = t * t * (3 - 2 * t);  // smoothstep
    }
    return mask;
}

// The mouth region's own appearance: texture regressed on the mouth's points
// over the person's frames (aligned to the photo); the map is zero outside
// the region (mask 0).
struct MouthRegression {
    Eigen::VectorXf meanTexture;  // at the frames' mean mouth shape
    Eigen::VectorXf meanShape;    // 40 mouth coordinates, in the photo's frame
    Eigen::MatrixXf map;          // textureSize x 40
};

MouthRegression regressMouth(const PiecewiseAffineWarp& warp, const std::vector<float>& mask, const Shape& landmarks,
                             const std::vector<FaceFrame>& frames, float ridge) {
    constexpr int kMouthCoords = 2 * (kPoints - kMouthFirst);
    const Eigen::Index K = Eigen::Index(frames.size()), T = warp.textureSize();
    Eigen::MatrixXf X(K, kMouthCoords), Y(K, T);
    const Shape stable = points(landmarks, kStableFirst, kStableEnd);
    for (Eigen::Index k = 0; k < K; ++k) {
        const FaceFrame& f = frames[size_t(k)];
        if (f.landmarks.size() != 2 * kPoints || !f.landmarks.allFinite() || f.image.empty())
            throw std::invalid_argument("retarget: mouth frame " + std::to_string(k) + " has no 68 finite landmarks");
        const Similarity toPhoto = alignSimilarity(points(f.landmarks, kStableFirst, kStableEnd), stable);
        X.row(k) = toPhoto.apply(f.landmarks).tail(kMouthCoords).transpose();
        Eigen::VectorXf t(T);
        warp.sample(f.image, f.landmarks, t.data());
        Y.row(k) = t.transpose();
    }
    MouthRegression r;
    r.meanShape = X.colwise().mean().transpose();
    r.meanTexture = Y.colwise().mean().transpose();
    X.rowwise() -= r.meanShape.transpose();
    Y.rowwise() -= r.meanTexture.transpose();
    for (int i = 0; i < warp.pixelCount(); ++i)
        if (mask[size_t(i)] <= 0) Y.middleCols(3 * i, 3).setZero();
    // Ridge: (X'X + lambda I)^-1 X'Y, lambda in units of the mean variance per coordinate.
    Eigen::MatrixXd G = (X.transpose() * X).cast<double>();
    const double lambda = ridge * G.trace() / kMouthCoords;
    G.diagonal().array() += std::max(lambda, 1e-9);
    r.map = (G.ldlt().solve((X.transpose() * Y).cast<double>())).transpose().cast<float>();
    return r;
}

}  // namespace

AamModel retarget(const AamModel& source, const Eigen::VectorXf& rest, const Image& photo, const Shape& landmarks,
                  const RetargetOptions& options, const std::vector<FaceFrame>& mouthFrames) {
    const AamModel::Parts& S = source.parts();
    if (source.pointCount() != kPoints)
        throw std::invalid_argument("retarget: the source AAM has " + std::to_string(source.pointCount()) +
                                    " points, not dlib's 68");
    if (landmarks.size() != 2 * kPoints || !landmarks.allFinite())
        throw std::invalid_argument("retarget: expected 68 finite landmarks");
    if (rest.size() != source.paramCount())
        throw std::invalid_argument("retarget: the rest face has " + std::to_string(rest.size()) +
                                    " parameters, the AAM " + std::to_string(source.paramCount()));
    if (photo.empty()) throw std::invalid_argument("retarget: empty photo");
    if (!(options.maxTextureScale >= 1)) throw std::invalid_argument("retarget: maxTextureScale must be at least 1");
    if (!mouthFrames.empty() && mouthFrames.size() < kMinMouthFrames)
        throw std::invalid_argument("retarget: " + std::to_string(mouthFrames.size()) + " mouth frames, at least " +
                                    std::to_string(kMinMouthFrames) + " needed");

    // Shape: the source's motion from its rest face, aligned onto the photo's face.
    const Shape restShape = source.shapeFromParams(rest);
    const Similarity align =
        alignSimilarity(points(restShape, kStableFirst, kStableEnd), points(landmarks, kStableFirst, kStableEnd));
    const float sourceMouth = align.scale() * distance(restShape, kLeftCorner, kRightCorner);
    if (!(sourceMouth > 0) || !(distance(landmarks, kLeftCorner, kRightCorner) > 0))
        throw std::invalid_argument("retarget: a mouth without width");
    const float mouthRatio = distance(landmarks, kLeftCorner, kRightCorner) / sourceMouth;
    const Eigen::Index P = source.paramCount();
    Eigen::MatrixXf shapeBasis(2 * kPoints, P);
    for (int i = 0; i < kPoints; ++i) {
        const float f = i >= kMouthFirst ? mouthRatio : 1.f;
        const auto x = S.shapeBasis.row(2 * i), y = S.shapeBasis.row(2 * i + 1);
        shapeBasis.row(2 * i) = f * (align.a * x - align.b * y);
        shapeBasis.row(2 * i + 1) = f * (align.b * x + align.a * y);
    }

    // Texture frame: the source's, scaled to the photo's resolution.
    const float scale = std::clamp(align.scale() * spread(S.meanShape) / spread(S.warp.frameShape()), 1.f,
                                   options.maxTextureScale);
    PiecewiseAffineWarp warp(scale * S.warp.frameShape(), S.triangles, int(std::ceil(scale * float(S.warp.width()))),
                             int(std::ceil(scale * float(S.warp.height()))));
    const std::vector<float> mask = mouthMask(warp);

    Eigen::VectorXf photoTexture(warp.textureSize());
    warp.sample(photo, landmarks, photoTexture.data());
    Eigen::MatrixXf textureBasis;
    Eigen::VectorXf restTexture = photoTexture;  // the texture at the rest parameters
    std::optional<MouthInterior> interior;
    if (mouthFrames.empty()) {
        // The source's appearance changes at the photo's brightness: one gain for
        // all three channels (per channel, a photo's colour cast, e.g. a blue
        // backdrop's, would tint the teeth).
        const Resampler resample(S.warp, warp, scale);
        const Eigen::VectorXf sourceRest = resample.apply(source.textureFromParams(rest));
        double photoLevel = 0, sourceLevel = 0;
        for (int i = 0; i < warp.textureSize(); ++i) {
            photoLevel += mask[size_t(i / 3)] * photoTexture[i];
            sourceLevel += mask[size_t(i / 3)] * sourceRest[i];
        }
        const double gain = sourceLevel > 1e-6 ? photoLevel / sourceLevel : 1.0;
        textureBasis = resample.apply(S.textureBasis);
        for (int i = 0; i < warp.pixelCount(); ++i)
            for (int c = 0; c < 3; ++c) textureBasis.row(3 * i + c) *= float(mask[size_t(i)] * gain);
        // The source's teeth and tongue, at the photo's brightness too.
        if (S.interior) interior = S.interior->withGain(std::clamp(float(gain) * S.interior->gain(), 1e-3f, 1e3f));
    } else {
        // The person's own: the regression at the retargeted mouth, blended into the photo by the mask.
        const MouthRegression own = regressMouth(warp, mask, landmarks, mouthFrames, options.ridge);
        const Eigen::Index mouth = 2 * kMouthFirst, coords = 2 * (kPoints - kMouthFirst);
        textureBasis = own.map * shapeBasis.middleRows(mouth, coords);
        const Eigen::VectorXf atRest = own.meanTexture + own.map * (landmarks.segment(mouth, coords) - own.meanShape);
        for (int i = 0; i < warp.pixelCount(); ++i)
            for (int c = 0; c < 3; ++c) {
                const float m = mask[size_t(i)];
                restTexture[3 * i + c] = (1 - m) * photoTexture[3 * i + c] + m * atRest[3 * i + c];
                textureBasis.row(3 * i + c) *= m;
            }
        // And their own teeth and tongue, as sharp as their video.
        std::vector<MouthInterior::Sample> samples;
        for (const FaceFrame& f : mouthFrames)
            samples.push_back(MouthInterior::sample(f.image, f.landmarks, Photometric{}));
        interior = buildMouthInterior(samples, options.interiorExemplars);
    }

    AamModel::Parts F;
    F.frameWidth = photo.width;
    F.frameHeight = photo.height;
    F.referencePose = align * S.referencePose;
    F.meanShape = landmarks - shapeBasis * rest;
    F.shapeBasis = std::move(shapeBasis);
    F.triangles = S.triangles;
    F.meanTexture = restTexture - textureBasis * rest;
    F.textureBasis = std::move(textureBasis);
    F.warp = std::move(warp);
    F.paramVariance = S.paramVariance;
    F.shapeWeight = S.shapeWeight;
    F.background = photo;
    F.stats = S.stats;
    F.basisBits = S.basisBits;
    F.interior = std::move(interior);
    return AamModel(std::move(F));
}

}  // namespace mp::aam
