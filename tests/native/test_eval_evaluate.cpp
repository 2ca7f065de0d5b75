#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "eval/evaluate.hpp"
#include "eval/metrics.hpp"

using namespace mp::eval;

namespace {

// Predicts the first V audio columns as the visual parameters: its errors
// are known exactly from how the test builds audio and visual.
class Echo : public AudioToVisual {
public:
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override {
        requireTrainingPairs(name(), audio, visual);
        width_ = visual[0].cols();
    }
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override { return audio.leftCols(width_); }
    std::string name() const override { return "echo"; }

private:
    Eigen::Index width_ = 0;
};

// A face whose lower inner lip (points 65-67) moves down by 10 px per unit of
// parameter 0; eyes 60 px apart, inner lips 4 px apart at parameter 0.
Eigen::VectorXf face(const Eigen::VectorXf& params) {
    Eigen::VectorXf l(136);
    for (int i = 0; i < 68; ++i) l[2 * i] = float(100 + i), l[2 * i + 1] = 150;
    for (int i = 36; i < 42; ++i) l[2 * i] = 100, l[2 * i + 1] = 100;
    for (int i = 42; i < 48; ++i) l[2 * i] = 160, l[2 * i + 1] = 100;
    for (int i : {61, 62, 63}) l[2 * i + 1] = 200;
    for (int i : {65, 66, 67}) l[2 * i + 1] = 204 + 10 * params[0];
    return l;
}

EvalSequence sequence(const Eigen::VectorXd& p0, double predictionOffset) {
    EvalSequence s;
    const Eigen::Index t = p0.size();
    s.visual.resize(t, 2);
    s.visual.col(0) = p0;
    s.visual.col(1).setConstant(1);
    s.audio = s.visual.array() + predictionOffset;
    s.landmarks.resize(t, 136);
    for (Eigen::Index i = 0; i < t; ++i) s.landmarks.row(i) = face(s.visual.row(i).transpose().cast<float>()).cast<double>().transpose();
    return s;
}

}  // namespace

TEST(EvalEvaluate, ScoresAgainstHandComputation) {
    Eigen::VectorXd p0(5);
    p0 << 0, 0.5, 1, 0.2, 0;
    std::vector<EvalSequence> test{sequence(p0, 0.3)};
    // Frame 3 is unusable: its prediction is wrecked, and it must not count.
    test[0].audio(3, 0) = 50;
    test[0].usable = {1, 1, 1, 0, 1};
    test[0].landmarks.row(3).setConstant(NAN);
    Echo echo;
    const MethodScores s = evaluateMethod(echo, test, test, face);
    EXPECT_EQ(s.method, "echo");
    EXPECT_NEAR(s.rmsAam, 0.3, 1e-12);    // every usable entry is 0.3 off
    EXPECT_NEAR(s.rmsDelta, 0.0, 1e-12);  // consecutive usable pairs (0,1), (1,2) move alike
    // Only the three lower inner-lip points move: 3 px each of the 20 mouth points.
    EXPECT_NEAR(s.lmdPx, 3.0 * 3 / 20, 1e-4);
    EXPECT_NEAR(s.mouthCorr, 1.0, 1e-6);  // a constant offset keeps the opening's shape
    ASSERT_EQ(s.predicted.size(), 1u);
    EXPECT_EQ(s.predicted[0](3, 0), 50);
}

TEST(EvalEvaluate, LandmarkScoresNeedAReconstruction) {
    Eigen::VectorXd p0(4);
    p0 << 0, 1, 0, 1;
    const std::vector<EvalSequence> data{sequence(p0, 0)};
    Echo echo;
    const MethodScores s = evaluateMethod(echo, data, data, LandmarkReconstruction());
    EXPECT_NEAR(s.rmsAam, 0, 1e-15);
    EXPECT_TRUE(std::isnan(s.lmdPx));
    EXPECT_TRUE(std::isnan(s.mouthCorr));
    std::vector<EvalSequence> bad = data;
    bad[0].usable = {1, 1};
    EXPECT_THROW(evaluateMethod(echo, data, bad, face), std::invalid_argument);
    EXPECT_THROW(evaluateMethod(echo, data, {}, face), std::invalid_argument);
}

TEST(EvalEvaluate, RepeatedRandomSplitsAreDisjointAndSeeded) {
    const auto splits = repeatedRandomSplits(236, 10, 50, 20, 4);
    ASSERT_EQ(splits.size(), 10u);
    for (const auto& s : splits) {
        std::set<size_t> all(s.train.begin(), s.train.end());
        all.insert(s.test.begin(), s.test.end());
        EXPECT_EQ(all.size(), 70u);
        EXPECT_LT(*all.rbegin(), 236u);
    }
    EXPECT_NE(splits[0].train, splits[1].train);
    EXPECT_EQ(repeatedRandomSplits(236, 10, 50, 20, 4)[7].test, splits[7].test);
    EXPECT_THROW(repeatedRandomSplits(60, 1, 50, 20, 4), std::invalid_argument);
}

TEST(EvalEvaluate, StandardMethodsAreTheComparison) {
    std::vector<std::string> names;
    for (const auto& m : standardMethods()) names.push_back(m->name());
    EXPECT_EQ(names, (std::vector<std::string>{"mean-face", "energy-regression", "ridge-regression",
                                               "nearest-neighbour", "voice-puppetry"}));
}
