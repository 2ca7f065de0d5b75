#include <gtest/gtest.h>

#include <set>

#include "eval/baselines.hpp"
#include "eval/metrics.hpp"
#include "eval/voice_puppetry.hpp"
#include "eval_test_util.hpp"

using namespace mp::eval;

namespace {

// Cross-modal data from one hidden state sequence: each state has a face
// (visual mean) and a sound (audio mean); both are observed with noise.
struct CrossModal {
    Eigen::MatrixXd transition, visualMeans, audioMeans;
    Eigen::VectorXd initial;
    std::vector<Eigen::MatrixXd> audio, visual;
    std::vector<std::vector<int>> states;

    CrossModal() : transition(4, 4), visualMeans(4, 3), audioMeans(4, 5) {
        transition << 0.85, 0.05, 0.05, 0.05,
                      0.05, 0.85, 0.05, 0.05,
                      0.05, 0.05, 0.85, 0.05,
                      0.10, 0.10, 0.10, 0.70;
        visualMeans << 0, 0, 0,
                       3, 0, 1,
                       0, 3, -1,
                       3, 3, 2;
        audioMeans << 1, 0, 0, 0, -1,
                      0, 2, 0, 1, 0,
                      -1, 0, 2, 0, 1,
                      0, -1, 0, 2, 2;
        initial = Eigen::VectorXd::Constant(4, 0.25);
    }

    void generate(int sequences, int frames, uint64_t seed) {
        std::mt19937_64 rng(seed);
        for (int s = 0; s < sequences; ++s) {
            states.push_back(mp::test::sampleStates(transition, initial, frames, rng));
            visual.push_back(mp::test::emit(states.back(), visualMeans, 0.3, rng));
            audio.push_back(mp::test::emit(states.back(), audioMeans, 0.5, rng));
        }
    }
};

VoicePuppetryOptions fourStates() {
    VoicePuppetryOptions o;
    o.facial.states = 4;
    o.facial.seed = 3;
    o.audioContext = 0;
    return o;
}

}  // namespace

TEST(EvalVoicePuppetry, AudioDecodingRecoversTheTrueStates) {
    CrossModal train, test;
    train.generate(30, 80, 1);
    test.generate(5, 80, 2);
    VoicePuppetry vp(fourStates());
    vp.train(train.audio, train.visual);

    // Facial states carry [position, velocity] means; match them to the true faces.
    Eigen::MatrixXd faces(4, 3);
    for (int k = 0; k < 4; ++k) faces.row(k) = vp.facialHmm().states()[size_t(k)].mean().head(3).transpose();
    const std::vector<int> match = mp::test::matchRows(faces, train.visualMeans);
    ASSERT_EQ(std::set<int>(match.begin(), match.end()).size(), 4u);
    // The re-estimated audio densities found each state's sound.
    for (int k = 0; k < 4; ++k)
        EXPECT_LT((vp.audioStates()[size_t(k)].mean().transpose() - train.audioMeans.row(match[size_t(k)])).norm(), 0.15);

    size_t correct = 0, total = 0;
    for (size_t s = 0; s < test.audio.size(); ++s) {
        const std::vector<int> path = vp.decodeStates(test.audio[s]);
        for (size_t t = 0; t < path.size(); ++t) correct += match[size_t(path[t])] == test.states[s][t];
        total += path.size();
    }
    EXPECT_GT(double(correct) / total, 0.97) << correct << " of " << total;
}

TEST(EvalVoicePuppetry, PredictsFacesFromAudioBetterThanTheMeanFace) {
    CrossModal train, test;
    train.generate(30, 80, 3);
    test.generate(5, 80, 4);
    std::vector<Eigen::MatrixXd> truthFaces;  // the noise-free face of each true state
    for (const auto& s : test.states) {
        Eigen::MatrixXd f(Eigen::Index(s.size()), 3);
        for (size_t t = 0; t < s.size(); ++t) f.row(Eigen::Index(t)) = test.visualMeans.row(s[t]);
        truthFaces.push_back(f);
    }
    MeanFace mean;
    mean.train(train.audio, train.visual);
    for (auto decoding : {VoicePuppetryOptions::Decoding::Viterbi, VoicePuppetryOptions::Decoding::Posterior}) {
        VoicePuppetryOptions o = fourStates();
        o.decoding = decoding;
        VoicePuppetry vp(o);
        vp.train(train.audio, train.visual);
        std::vector<Eigen::MatrixXd> vpOut, meanOut;
        for (const auto& a : test.audio) {
            vpOut.push_back(vp.predict(a));
            meanOut.push_back(mean.predict(a));
        }
        // States are 3+ apart; a correct decoding with smooth transitions is
        // far closer than the mean face (about 2 off on average).
        EXPECT_LT(rmsError(vpOut, truthFaces), 0.35);
        EXPECT_GT(rmsError(meanOut, truthFaces), 1.2);
    }
}

TEST(EvalVoicePuppetry, StateCountIsChosenOnValidation) {
    CrossModal train;
    train.generate(20, 60, 5);
    VoicePuppetryOptions o = fourStates();
    // One state cannot tell the faces apart; four can.
    EXPECT_EQ(selectStateCount(train.audio, train.visual, {1, 4}, o), 4);
    auto model = makeValidatedVoicePuppetry({1, 4}, o);
    model->train(train.audio, train.visual);
    EXPECT_EQ(model->chosenLabel(), "states=4");
    ASSERT_EQ(model->validation().errors.size(), 2u);
    EXPECT_LT(model->validation().errors[1], model->validation().errors[0]);
    EXPECT_EQ(model->predict(train.audio[0]).rows(), train.audio[0].rows());
}

TEST(EvalVoicePuppetry, RejectsBadInput) {
    VoicePuppetry vp(fourStates());
    EXPECT_THROW(vp.predict(Eigen::MatrixXd::Zero(3, 5)), std::logic_error);
    EXPECT_THROW(vp.train({Eigen::MatrixXd::Zero(4, 5)}, {Eigen::MatrixXd::Zero(3, 3)}), std::invalid_argument);
    EXPECT_THROW(vp.train({Eigen::MatrixXd::Zero(1, 5)}, {Eigen::MatrixXd::Zero(1, 3)}), std::invalid_argument);
    CrossModal train;
    train.generate(4, 40, 6);
    vp.train(train.audio, train.visual);
    EXPECT_THROW(vp.predict(Eigen::MatrixXd::Zero(3, 4)), std::invalid_argument);  // trained on 5 audio features
    // A single frame has no velocity: its face comes from the position term alone.
    EXPECT_EQ(vp.predict(train.audio[0].topRows(1)).rows(), 1);
}
