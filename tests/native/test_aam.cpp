// Active Appearance Model on real GRID frames with dlib landmarks (fixtures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "aam/params_csv.hpp"
#include "face/corpus_aam.hpp"
#include "io/landmarks_csv.hpp"
#include "test_paths.hpp"

using namespace mp::aam;

namespace {

struct Clip {
    std::vector<Image> frames;
    std::vector<Shape> shapes;  // frames with landmarks only
    std::vector<int> index;     // their frame numbers
};

const Clip& clip(const std::string& id) {
    static std::map<std::string, Clip> cache;
    auto it = cache.find(id);
    if (it != cache.end()) return it->second;
    Clip c;
    c.frames = mp::face::readVideoFrames(mp::test::gridS1(id));
    const Eigen::MatrixXf lm = mp::io::readLandmarksCsv(mp::test::fixture("aam/" + id + ".csv"));
    for (Eigen::Index t = 0; t < lm.rows(); ++t)
        if (lm.row(t).allFinite()) {
            c.shapes.push_back(lm.row(t).transpose());
            c.index.push_back(int(t));
        }
    return cache.emplace(id, std::move(c)).first->second;
}

// A model of one clip, every frame's texture.
const AamModel& clipModel(int textureWidth = 80) {
    static std::map<int, AamModel> cache;
    auto it = cache.find(textureWidth);
    if (it != cache.end()) return it->second;
    const Clip& c = clip("bbaf2n");
    TrainingOptions o;
    o.textureWidth = textureWidth;
    const AamTrainer trainer(c.shapes, 360, 288, o);
    Eigen::MatrixXf textures(c.shapes.size(), trainer.warp().textureSize());
    Eigen::VectorXf g(textures.cols());
    for (size_t i = 0; i < c.shapes.size(); ++i) {
        trainer.warp().sample(c.frames[c.index[i]], c.shapes[i], g.data());
        textures.row(i) = g.transpose();
    }
    return cache.emplace(textureWidth, trainer.build(textures, c.shapes, c.frames[0])).first->second;
}

double rmsPointError(const Shape& a, const Shape& b) { return std::sqrt((a - b).squaredNorm() / double(a.size() / 2)); }

}  // namespace

TEST(AamProcrustes, AlignmentRecoversAKnownSimilarity) {
    const Shape s = clip("bbaf2n").shapes[10];
    for (const auto& truth : {Similarity::fromScaleAngle(1.3f, 0.4f, 12, -30), Similarity::fromScaleAngle(0.6f, -1.2f, -5, 7),
                              Similarity::fromScaleAngle(2.0f, 3.0f, 100, 0)}) {
        const Similarity est = alignSimilarity(s, truth.apply(s));
        EXPECT_NEAR(est.scale(), truth.scale(), 1e-4);
        EXPECT_NEAR(est.angle(), truth.angle(), 1e-4);
        EXPECT_NEAR(est.tx, truth.tx, 1e-2);
        EXPECT_NEAR(est.ty, truth.ty, 1e-2);
        EXPECT_LT(rmsPointError(est.inverse().apply(truth.apply(s)), s), 1e-3);
    }
}

TEST(AamProcrustes, GpaPosesRecoverTheTransformsBetweenCopies) {
    // Copies of real shapes moved by known transforms: GPA must see through the
    // moves, so the pose of copy i relative to its original is the applied transform.
    const Clip& c = clip("bbaf2n");
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Shape> shapes;
    std::vector<Similarity> applied;
    for (int i = 0; i < 20; ++i) {
        const Similarity t = Similarity::fromScaleAngle(1 + 0.5f * u(rng), 0.5f * u(rng), 50 * u(rng), 50 * u(rng));
        shapes.push_back(c.shapes[i]);
        shapes.push_back(t.apply(c.shapes[i]));
        applied.push_back(t);
    }
    const ProcrustesResult r = generalisedProcrustes(shapes);
    EXPECT_NEAR(r.mean.norm(), 1.0, 1e-5);
    EXPECT_NEAR(centroid(r.mean).norm(), 0.0, 1e-5);
    for (int i = 0; i < 20; ++i) {
        const Similarity rel = r.poses[2 * i + 1] * r.poses[2 * i].inverse();
        EXPECT_NEAR(rel.scale(), applied[i].scale(), 1e-3) << i;
        EXPECT_NEAR(rel.angle(), applied[i].angle(), 1e-3) << i;
        EXPECT_NEAR(rel.tx, applied[i].tx, 0.05) << i;
        EXPECT_NEAR(rel.ty, applied[i].ty, 0.05) << i;
    }
}

TEST(AamProcrustes, DegenerateShapesAreRejected) {
    EXPECT_THROW(alignSimilarity(Shape::Zero(136), clip("bbaf2n").shapes[0]), std::invalid_argument);
    EXPECT_THROW(alignSimilarity(Shape::Ones(10), Shape::Ones(12)), std::invalid_argument);
    EXPECT_THROW(generalisedProcrustes({}), std::invalid_argument);
}

TEST(AamDelaunay, MeanShapeTriangulationIsDelaunayAndCoversTheHull) {
    const Shape& s = clipModel().meanShape();
    const auto tris = delaunay(s, 0.f);  // nothing dropped: must tile the convex hull exactly
    double area = 0;
    for (const auto& t : tris) {
        area += std::abs(signedArea(s, t));
        // Empty circumcircle: no other landmark strictly inside (the Delaunay property).
        const double ax = s[2 * t[0]], ay = s[2 * t[0] + 1], bx = s[2 * t[1]], by = s[2 * t[1] + 1];
        const double cx = s[2 * t[2]], cy = s[2 * t[2] + 1];
        for (int p = 0; p < s.size() / 2; ++p) {
            if (p == t[0] || p == t[1] || p == t[2]) continue;
            const double px = s[2 * p], py = s[2 * p + 1];
            const double m[3][3] = {{ax - px, ay - py, (ax - px) * (ax - px) + (ay - py) * (ay - py)},
                                    {bx - px, by - py, (bx - px) * (bx - px) + (by - py) * (by - py)},
                                    {cx - px, cy - py, (cx - px) * (cx - px) + (cy - py) * (cy - py)}};
            double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
            if (signedArea(s, t) < 0) det = -det;
            EXPECT_LE(det, 1e-3 * std::abs(signedArea(s, t)) * 100) << "point " << p << " inside a circumcircle";
        }
    }
    // Convex hull area by the monotone chain.
    std::vector<std::pair<double, double>> pts;
    for (int p = 0; p < s.size() / 2; ++p) pts.push_back({s[2 * p], s[2 * p + 1]});
    std::sort(pts.begin(), pts.end());
    std::vector<std::pair<double, double>> h(2 * pts.size());
    size_t k = 0;
    const auto cross = [](auto o, auto a, auto b) {
        return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
    };
    for (size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
        h[k++] = pts[i];
    }
    for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
        h[k++] = pts[i - 1];
    }
    double hull = 0;
    for (size_t i = 0; i + 1 < k; ++i) hull += h[i].first * h[i + 1].second - h[i + 1].first * h[i].second;
    EXPECT_NEAR(area, std::abs(hull) / 2, 1e-3 * area);
    EXPECT_EQ(tris.size(), 2 * 68 - 2 - (k - 1));  // Euler: 2n - 2 - hull vertices
}

TEST(AamWarp, ToTheMeanFrameAndBackReproducesTheFace) {
    // Texture at about the face's own size: the round trip should lose only interpolation.
    const AamModel& m = clipModel(104);
    const Clip& c = clip("bbaz4n");  // another clip: the warp must not depend on training frames
    for (int i : {0, 30, 60}) {
        const Image& frame = c.frames[c.index[i]];
        Eigen::VectorXf tex(m.warp().textureSize());
        m.warp().sample(frame, c.shapes[i], tex.data());
        Image back = frame;
        std::fill(back.rgb.begin(), back.rgb.end(), 0);
        std::vector<uint8_t> coverage;
        m.warp().render(tex.data(), c.shapes[i], back, &coverage);
        const long covered = std::count(coverage.begin(), coverage.end(), 1);
        EXPECT_GT(covered, 7000);  // the face is ~100 x 110 px
        EXPECT_GT(psnr(frame, back, coverage), 32.0) << "frame " << c.index[i];
    }
}

TEST(AamPca, KeepsTheStatedVarianceWithOrthonormalBasis) {
    const Clip& c = clip("bbaf2n");
    Eigen::MatrixXf x(c.shapes.size(), 136);
    for (size_t i = 0; i < c.shapes.size(); ++i) x.row(i) = c.shapes[i].transpose();
    for (double f : {0.5, 0.9, 0.95, 0.99}) {
        const Pca p = fitPca(x, f);
        EXPECT_GE(p.keptFraction(), f);
        EXPECT_LT((p.variances.sum() - p.variances[p.components() - 1]) / p.totalVariance, f);  // none to spare
        EXPECT_LT((p.basis.transpose() * p.basis - Eigen::MatrixXf::Identity(p.components(), p.components()))
                      .cwiseAbs().maxCoeff(), 1e-4);
    }
    // Independent check of the total: the trace of the sample covariance.
    const Eigen::MatrixXd centred = (x.rowwise() - x.colwise().mean()).cast<double>();
    const double trace = centred.squaredNorm() / double(x.rows() - 1);
    EXPECT_NEAR(fitPca(x, 0.95).totalVariance, trace, 1e-6 * trace);
    // The wide (Gram) path gives the same spectrum as the direct one.
    const Pca direct = fitPca(x.topRows(60), 0.99);
    Eigen::MatrixXf wide(60, 272);
    wide << x.topRows(60), x.topRows(60);  // 60 samples < 272 dims: Gram path; variances double
    const Pca w = fitPca(wide, 0.99);
    ASSERT_EQ(w.components(), direct.components());
    EXPECT_LT((w.variances - 2 * direct.variances).cwiseAbs().maxCoeff(), 1e-3 * direct.variances[0]);
    EXPECT_THROW(fitPca(x, 0.0), std::invalid_argument);
    EXPECT_THROW(fitPca(x.topRows(1), 0.9), std::invalid_argument);
}

TEST(AamModel, ReconstructsTrainingFrames) {
    const AamModel& m = clipModel();
    EXPECT_GE(m.stats().shapeVariance, 0.95);
    EXPECT_GE(m.stats().textureVariance, 0.95);
    EXPECT_GE(m.stats().combinedVariance, 0.95);
    const Clip& c = clip("bbaf2n");
    for (int i : {5, 40, 70}) {
        const Image& frame = c.frames[c.index[i]];
        const FrameParams f = m.project(c.shapes[i], frame);
        EXPECT_LT(rmsPointError(m.framedShape(f), c.shapes[i]), 1.0) << i;
        Image drawn = frame;
        std::vector<uint8_t> coverage;
        m.renderOver(f, drawn, &coverage);
        EXPECT_GT(psnr(frame, drawn, coverage), 30.0) << i;
    }
}

TEST(AamModel, ShapeFromParamsIntoABufferMatches) {
    const AamModel& m = clipModel();
    Eigen::VectorXf c = m.paramVariance().cwiseSqrt();
    const Eigen::VectorXf s = m.shapeFromParams(c);
    std::vector<float> buf(136);
    m.shapeFromParams(c.data(), buf.data());
    for (int i = 0; i < 136; ++i) EXPECT_FLOAT_EQ(buf[i], s[i]);
    EXPECT_LT((m.shapeFromParams(Eigen::VectorXf::Zero(m.paramCount())) - m.meanShape()).norm(), 1e-4);
    EXPECT_THROW(m.shapeFromParams(Eigen::VectorXf::Zero(m.paramCount() + 1)), std::invalid_argument);
}

TEST(AamModel, WrongSizedFrameGivesAClearError) {
    const AamModel& m = clipModel();
    const Image small(320, 240);
    try {
        m.project(clip("bbaf2n").shapes[0], small);
        FAIL() << "no error for a 320x240 frame";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("360x288"), std::string::npos) << e.what();
    }
    EXPECT_THROW(m.project(Shape::Zero(10), clip("bbaf2n").frames[0]), std::invalid_argument);
}

TEST(AamModel, SaveLoadUnderAPrefixKeepsTheModel) {
    const AamModel& m = clipModel();
    mp::io::Container c("model", 1);
    c.putVector("gp/something", Eigen::VectorXf::Ones(3));
    m.save(c, "aam/");
    const std::string path = mp::test::tempPath("aam-model.mpm");
    c.save(path);
    const AamModel l = AamModel::load(path);  // a full model file with an AAM inside
    ASSERT_EQ(l.paramCount(), m.paramCount());
    EXPECT_EQ(l.warp().pixels(), m.warp().pixels());
    const Eigen::VectorXf p = 0.5f * m.paramVariance().cwiseSqrt();
    EXPECT_LT((l.shapeFromParams(p) - m.shapeFromParams(p)).cwiseAbs().maxCoeff(), 1e-4);
    // The in-memory basis is already the quantised one, so loading changes nothing.
    EXPECT_LT((l.textureFromParams(p) - m.textureFromParams(p)).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_EQ(l.background().rgb, m.background().rgb);
    mp::io::Container empty("model", 1);
    EXPECT_THROW(AamModel::load(empty, "aam/"), mp::io::FormatError);
}

TEST(AamFit, SearchLowersTheResidualFromAPerturbedStart) {
    const AamModel& m = clipModel();
    const AamFitter fitter(m);
    const Clip& c = clip("bbaz4n");
    for (int i : {10, 50}) {
        const Image& frame = c.frames[c.index[i]];
        // Start 3 px off and 3% too big.
        const Shape start = Similarity::fromScaleAngle(1.03f, 0.02f, 3, -2).apply(c.shapes[i]);
        const FitResult r = fitter.fit(frame, start);
        EXPECT_GT(r.iterations, 0);
        EXPECT_LT(r.finalError, 0.8 * r.startError);
        // It moves back towards dlib's landmarks.
        EXPECT_LT(rmsPointError(m.framedShape(r.frame), c.shapes[i]), rmsPointError(start, c.shapes[i]));
    }
}

TEST(AamParamsCsv, RoundTripsAndRejectsBadRows) {
    Eigen::MatrixXf p(3, 2);
    p << 1.5f, -2, std::nanf(""), std::nanf(""), 0.25f, 3e-5f;
    const Eigen::MatrixXf q = parseParamsCsv(formatParamsCsv(p));
    ASSERT_EQ(q.rows(), 3);
    EXPECT_FLOAT_EQ(q(0, 0), 1.5f);
    EXPECT_TRUE(std::isnan(q(1, 1)));
    EXPECT_FLOAT_EQ(q(2, 1), 3e-5f);
    EXPECT_THROW(parseParamsCsv("frame,p0\n0,abc\n"), std::runtime_error);
    EXPECT_THROW(parseParamsCsv("frame,p1\n0,1\n"), std::runtime_error);
    EXPECT_THROW(parseParamsCsv("frame,p0\n1,1\n"), std::runtime_error);
}

TEST(AamBackground, MedianKeepsWholeColoursOfRealFrames) {
    // Three real frames of one clip: each output pixel is the colour of one input
    // frame (never channels mixed from different frames), and the static background
    // is the frames' own.
    const Clip& c = clip("bbaf2n");
    const std::vector<Image> frames = {c.frames[0], c.frames[37], c.frames[74]};
    const Image m = medianImage(frames);
    for (size_t p = 0; p < size_t(m.width) * m.height; p += 97) {
        bool found = false;
        for (const auto& f : frames) found = found || std::equal(&m.rgb[3 * p], &m.rgb[3 * p] + 3, &f.rgb[3 * p]);
        EXPECT_TRUE(found) << "pixel " << p;
    }
    EXPECT_THROW(medianImage({c.frames[0], Image(10, 10)}), std::invalid_argument);
}

TEST(AamBackground, MedoidIsTheFrameNearestTheMedian) {
    // Five real frames, one of them repeated: the repeated one is nearest the
    // median, and the result is that frame whole.
    const Clip& c = clip("bbaf2n");
    const std::vector<Image> frames = {c.frames[0], c.frames[37], c.frames[37], c.frames[37], c.frames[74]};
    EXPECT_EQ(medoidImage(frames).rgb, c.frames[37].rgb);
    EXPECT_THROW(medoidImage({}), std::invalid_argument);
}

TEST(AamCorpus, FramesBeyondTheModelsRangeAreMarkedUnusable) {
    const AamModel& m = clipModel();
    mp::io::CorpusClip c;
    c.id = "synthetic";
    const int T = 5;
    c.aam = Eigen::MatrixXf::Zero(T, m.paramCount());  // the mean face: plausible
    c.aam(3, 0) = 7.5f * std::sqrt(m.paramVariance()[0]);
    c.aam(4, m.paramCount() - 1) = -20.f * std::sqrt(m.paramVariance()[m.paramCount() - 1]);
    c.landmarks = Eigen::MatrixXf::Ones(T, 136);
    c.usable.assign(T, 1);
    c.detected.assign(T, 1);
    EXPECT_EQ(mp::face::flagImplausibleFrames(m, c, 8.f), 1);
    EXPECT_EQ(c.usable, (std::vector<uint8_t>{1, 1, 1, 1, 0}));
    EXPECT_EQ(c.detected[4], 0);
    EXPECT_FALSE(c.landmarks.row(4).allFinite());
    EXPECT_FALSE(c.aam.row(4).allFinite());
    EXPECT_TRUE(c.landmarks.topRows(4).allFinite());
    EXPECT_FLOAT_EQ(c.aam(3, 0), 7.5f * std::sqrt(m.paramVariance()[0]));
}

TEST(AamCorpus, CentringRemovesTheClipMeanOfUsableFramesOnly) {
    mp::io::CorpusClip c;
    c.aam = Eigen::MatrixXf::Random(6, 4);
    c.aam.row(2).setConstant(std::numeric_limits<float>::quiet_NaN());  // no face
    c.aam.row(5).setConstant(1000.f);                                   // unusable: must not enter the mean
    c.usable = {1, 1, 0, 1, 1, 0};
    const Eigen::MatrixXf before = c.aam;
    Eigen::RowVectorXf mean = Eigen::RowVectorXf::Zero(4);
    for (int t : {0, 1, 3, 4}) mean += before.row(t) / 4.f;
    mp::face::centreOnClipMean(c);
    for (int t : {0, 1, 3, 4}) EXPECT_TRUE(c.aam.row(t).isApprox(before.row(t) - mean, 1e-6f)) << t;
    EXPECT_TRUE(c.aam.row(2).array().isNaN().all());
    EXPECT_EQ(c.aam.row(5), before.row(5));
    Eigen::RowVectorXf after = Eigen::RowVectorXf::Zero(4);
    for (int t : {0, 1, 3, 4}) after += c.aam.row(t);
    EXPECT_LT(after.cwiseAbs().maxCoeff(), 1e-5f);
}

// SSIM against its closed form: on flat images only the luminance term is
// left, (2 mx my + c1) / (mx^2 + my^2 + c1); noise lowers it, identity is 1.
TEST(Image, SsimMatchesItsClosedFormOnFlatImagesAndFallsWithNoise) {
    mp::aam::Image a(40, 30), b(40, 30);
    std::fill(a.rgb.begin(), a.rgb.end(), uint8_t(100));
    std::fill(b.rgb.begin(), b.rgb.end(), uint8_t(130));
    const double c1 = (0.01 * 255) * (0.01 * 255);
    EXPECT_NEAR(mp::aam::ssim(a, b), (2 * 100.0 * 130 + c1) / (100.0 * 100 + 130.0 * 130 + c1), 1e-9);
    EXPECT_NEAR(mp::aam::ssim(a, a), 1.0, 1e-12);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> small(-10, 10), large(-40, 40);
    mp::aam::Image noisy = a, noisier = a;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        noisy.rgb[i] = uint8_t(100 + small(rng));
        noisier.rgb[i] = uint8_t(100 + large(rng));
    }
    const double s1 = mp::aam::ssim(noisy, noisy), s2 = mp::aam::ssim(a, noisy), s3 = mp::aam::ssim(a, noisier);
    EXPECT_NEAR(s1, 1.0, 1e-12);
    EXPECT_LT(s2, 1.0);
    EXPECT_LT(s3, s2);
}
