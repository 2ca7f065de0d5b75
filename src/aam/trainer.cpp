#include "aam/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

#include "aam/quantise.hpp"

namespace mp::aam {

namespace {

constexpr int kTextureMargin = 1;  // texture pixels around the mesh so bilinear taps stay inside

Eigen::MatrixXf rowsOf(const std::vector<Shape>& shapes) {
    Eigen::MatrixXf m(shapes.size(), shapes[0].size());
    for (size_t i = 0; i < shapes.size(); ++i) m.row(i) = shapes[i].transpose();
    return m;
}

// Mean scale, angle and translation of the poses: the typical placement of the face.
Similarity meanPose(const std::vector<Similarity>& poses) {
    double scale = 0, angle = 0, tx = 0, ty = 0;
    for (const auto& p : poses) scale += p.scale(), angle += p.angle(), tx += p.tx, ty += p.ty;
    const double n = double(poses.size());
    return Similarity::fromScaleAngle(float(scale / n), float(angle / n), float(tx / n), float(ty / n));
}

}  // namespace

AamTrainer::AamTrainer(const std::vector<Shape>& shapes, int frameWidth, int frameHeight, TrainingOptions options)
    : frameWidth_(frameWidth), frameHeight_(frameHeight), options_(options) {
    if (shapes.size() < 3) throw std::invalid_argument("AamTrainer: needs at least 3 training shapes");
    if (frameWidth <= 0 || frameHeight <= 0) throw std::invalid_argument("AamTrainer: bad frame size");
    if (options.textureWidth < 8 || options.textureWidth > 1024)
        throw std::invalid_argument("AamTrainer: texture width must be 8..1024 pixels, got " +
                                    std::to_string(options.textureWidth));
    if (options.basisBits != 8 && options.basisBits != 16)
        throw std::invalid_argument("AamTrainer: basis bits must be 8 or 16");
    for (const auto& s : shapes)
        if (!s.allFinite()) throw std::invalid_argument("AamTrainer: a training shape has non-finite coordinates");
    trainingShapes_ = int(shapes.size());

    const ProcrustesResult gpa = generalisedProcrustes(shapes);
    procrustesIterations_ = gpa.iterations;
    referencePose_ = meanPose(gpa.poses);
    const Shape meanPx = referencePose_.apply(gpa.mean);
    // Every shape brought to the reference pose; the PCA sees only non-rigid change.
    std::vector<Shape> aligned(shapes.size());
    for (size_t i = 0; i < shapes.size(); ++i) aligned[i] = alignSimilarity(shapes[i], meanPx).apply(shapes[i]);
    shapePca_ = fitPca(rowsOf(aligned), options.shapeVariance);

    triangles_ = delaunay(shapePca_.mean);
    // Texture frame: the mean shape scaled to the requested width, with a margin.
    const auto pts = Eigen::Map<const Eigen::Matrix2Xf>(shapePca_.mean.data(), 2, shapePca_.mean.size() / 2);
    const Eigen::Vector2f lo = pts.rowwise().minCoeff(), hi = pts.rowwise().maxCoeff();
    const float scale = float(options.textureWidth - 1) / (hi.x() - lo.x());
    Shape frame = shapePca_.mean;
    for (int i = 0; i < frame.size() / 2; ++i) {
        frame[2 * i] = (frame[2 * i] - lo.x()) * scale + kTextureMargin;
        frame[2 * i + 1] = (frame[2 * i + 1] - lo.y()) * scale + kTextureMargin;
    }
    warp_ = PiecewiseAffineWarp(frame, triangles_, options.textureWidth + 2 * kTextureMargin,
                                int(std::ceil((hi.y() - lo.y()) * scale)) + 1 + 2 * kTextureMargin);
}

AamModel AamTrainer::build(const Eigen::MatrixXf& textures, const std::vector<Shape>& landmarks,
                           Image background) const {
    const Eigen::Index n = textures.rows(), d = warp_.textureSize(), pixels = warp_.pixelCount();
    if (n < 3 || textures.cols() != d || Eigen::Index(landmarks.size()) != n)
        throw std::invalid_argument("AamTrainer::build: needs >= 3 textures of " + std::to_string(d) +
                                    " values with one landmark set each");
    requireSize(background, frameWidth_, frameHeight_, "AamTrainer::build: the background");

    // Photometric normalisation to the mean texture, which is itself re-estimated
    // from the normalised textures a few times (it converges in 2-3 rounds).
    Eigen::MatrixXf g = textures;
    Eigen::VectorXf mean = textures.colwise().mean().transpose();
    for (int round = 0; round < 3; ++round) {
        g = textures;
        for (Eigen::Index i = 0; i < n; ++i) {
            Eigen::VectorXf row = g.row(i).transpose();
            normalisePhotometric(row.data(), mean.data(), int(pixels));
            g.row(i) = row.transpose();
        }
        mean = g.colwise().mean().transpose();
    }
    const Pca texturePca = fitPca(g, options_.textureVariance);

    // Shape and texture parameters of the same frames, shape weighted so a pixel of
    // shape change counts as much as its typical effect in texture units (Cootes).
    const Shape& meanShape = shapePca_.mean;
    const float ws = float(std::sqrt(texturePca.totalVariance / shapePca_.totalVariance));
    const int ks = shapePca_.components(), kt = texturePca.components();
    Eigen::MatrixXf joint(n, ks + kt);
    for (Eigen::Index i = 0; i < n; ++i) {
        const Shape ref = alignSimilarity(landmarks[i], meanShape).apply(landmarks[i]);
        joint.row(i).head(ks) = ws * shapePca_.project(ref).transpose();
        joint.row(i).tail(kt) = texturePca.basis.transpose() * (g.row(i).transpose() - texturePca.mean);
    }
    const Pca combined = fitPca(joint, options_.combinedVariance, 0, /*centred=*/false);

    AamModel::Parts p;
    p.frameWidth = frameWidth_;
    p.frameHeight = frameHeight_;
    p.referencePose = referencePose_;
    p.meanShape = meanShape;
    p.shapeBasis = shapePca_.basis * combined.basis.topRows(ks) / ws;
    p.triangles = triangles_;
    p.warp = warp_;
    p.meanTexture = texturePca.mean;
    // Quantised now, so the model in memory is exactly the one that is saved.
    const Quantised q = quantiseColumns(texturePca.basis * combined.basis.bottomRows(kt), options_.basisBits);
    p.textureBasis = dequantiseColumns(q.array, q.scales, "texture basis");
    p.paramVariance = combined.variances;
    p.shapeWeight = ws;
    p.background = std::move(background);
    p.basisBits = options_.basisBits;
    p.stats.shapeModes = ks;
    p.stats.textureModes = kt;
    p.stats.shapeVariance = shapePca_.keptFraction();
    p.stats.textureVariance = texturePca.keptFraction();
    p.stats.combinedVariance = combined.keptFraction();
    p.stats.trainingShapes = trainingShapes_;
    p.stats.trainingTextures = int(n);
    return AamModel(std::move(p));
}

Image medianImage(const std::vector<Image>& images) {
    if (images.empty()) throw std::invalid_argument("medianImage: no images");
    for (const auto& im : images) requireSize(im, images[0].width, images[0].height, "medianImage: an image");
    Image out(images[0].width, images[0].height);
    // Per pixel, the whole colour of the image whose brightness is the median: a
    // per-channel median would mix channels of different images (hair and skin
    // make orange).
    std::vector<std::pair<int, size_t>> luma(images.size());
    for (size_t p = 0; p < size_t(out.width) * out.height; ++p) {
        for (size_t k = 0; k < images.size(); ++k) {
            const uint8_t* c = &images[k].rgb[3 * p];
            luma[k] = {299 * c[0] + 587 * c[1] + 114 * c[2], k};
        }
        std::nth_element(luma.begin(), luma.begin() + luma.size() / 2, luma.end());
        std::copy_n(&images[luma[luma.size() / 2].second].rgb[3 * p], 3, &out.rgb[3 * p]);
    }
    return out;
}

Image medoidImage(const std::vector<Image>& images) {
    const Image median = medianImage(images);
    size_t best = 0;
    uint64_t bestDistance = UINT64_MAX;
    for (size_t k = 0; k < images.size(); ++k) {
        uint64_t d = 0;
        for (size_t i = 0; i < median.rgb.size(); ++i) d += uint64_t(std::abs(int(images[k].rgb[i]) - median.rgb[i]));
        if (d < bestDistance) bestDistance = d, best = k;
    }
    return images[best];
}

}  // namespace mp::aam
