// Avatar channels (synth/avatar.hpp) on real faces: the opening measure is
// the evaluation's mouth opening, every channel stays in [0, 1] and the
// visemes sum to 1 on a held-out clip's tracked face, open and closed mouths
// get open and closed visemes, the channels of the shipped model's synthesis
// follow the ones of the speaker's real face, the shipped model's visemes
// name the held-out face's labelled visemes more often than the majority
// class does, and the calibration survives a model file's round trip and is
// validated on load. The viseme labels (train/viseme_labels.hpp) from GRID's
// word alignments and CMU's dictionary.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include "audio_test_util.hpp"
#include "eval/metrics.hpp"
#include "io/container.hpp"
#include "io/landmarks_csv.hpp"
#include "synth/avatar.hpp"
#include "synth/synthesizer.hpp"
#include "test_paths.hpp"
#include "train/viseme_labels.hpp"
#include "viseme_test_util.hpp"

using namespace mp;
using synth::AvatarFrame;

namespace {

Eigen::MatrixXf tracked(const std::string& id) { return io::readLandmarksCsv(test::fixture("aam/" + id + ".csv")); }

std::vector<int> labels(const std::string& id, long frames) {
    return train::visemeLabels(train::readWordAlignment(test::sharedDir() + "/data/grid-s1/align/" + id + ".align"),
                               test::cmuDictionary(), frames, 25.0);
}

// From a training clip's tracked face (bbaf2n is in models/splits/train.txt).
const synth::AvatarCalibration& calibration() {
    static const Eigen::MatrixXf lm = tracked("bbaf2n");
    static const auto c = synth::AvatarCalibration::fromTracked({lm}, {labels("bbaf2n", lm.rows())});
    return c;
}

std::vector<AvatarFrame> channelsOf(const Eigen::MatrixXf& landmarks, std::vector<Eigen::Index>* rows = nullptr) {
    std::vector<AvatarFrame> out;
    Eigen::Matrix<float, 1, 136> row;
    for (Eigen::Index t = 0; t < landmarks.rows(); ++t) {
        if (!landmarks.row(t).allFinite()) continue;
        row = landmarks.row(t);
        out.push_back(synth::avatarFrame(calibration(), row.data()));
        if (rows) rows->push_back(t);
    }
    return out;
}

Eigen::VectorXd channel(const std::vector<AvatarFrame>& frames, int blendshape) {
    Eigen::VectorXd v(frames.size());
    for (size_t i = 0; i < frames.size(); ++i)
        v[long(i)] = blendshape < 0 ? frames[i].mouthOpen : frames[i].blendshapes[size_t(blendshape)];
    return v;
}

float weightOf(const AvatarFrame& f, std::initializer_list<const char*> names) {
    float w = 0;
    for (const char* n : names)
        for (int v = 0; v < synth::kVisemeCount; ++v)
            if (std::string(synth::kVisemeNames[size_t(v)]) == n) w += f.visemes[size_t(v)];
    return w;
}

}  // namespace

TEST(Avatar, TheOpeningMeasureIsTheEvaluationsMouthOpening) {
    const Eigen::MatrixXf lm = tracked("bbaz4n");
    const Eigen::VectorXd reference = eval::mouthOpening(lm.cast<double>());
    Eigen::Matrix<float, 1, 136> row;
    for (Eigen::Index t = 0; t < lm.rows(); ++t) {
        row = lm.row(t);
        EXPECT_NEAR(synth::mouthMeasures(row.data())[1], reference[t], 1e-5) << "frame " << t;
    }
}

TEST(Avatar, HeldOutFaceGivesBoundedChannelsAndVisemesOfItsShape) {
    const Eigen::MatrixXf lm = tracked("bbaz4n");
    const std::vector<AvatarFrame> frames = channelsOf(lm);
    ASSERT_GT(frames.size(), 50u);
    for (const auto& f : frames) {
        EXPECT_GE(f.mouthOpen, 0.0f);
        EXPECT_LE(f.mouthOpen, 1.0f);
        for (float b : f.blendshapes) EXPECT_TRUE(b >= 0.0f && b <= 1.0f) << b;
        float sum = 0;
        for (float v : f.visemes) {
            EXPECT_TRUE(v >= 0.0f && v <= 1.0f) << v;
            sum += v;
        }
        EXPECT_NEAR(sum, 1.0f, 1e-5f);
    }
    const Eigen::VectorXd open = channel(frames, -1), truth = eval::mouthOpening(lm.cast<double>());
    EXPECT_GT(eval::pearson(open, truth), 0.9);  // clamped at the speaker's range, otherwise the same measure
    EXPECT_GT(eval::pearson(channel(frames, 0), truth), 0.4);  // the jaw opens with the lips (the chin's landmark is noisy)
    Eigen::Index widest, narrowest;
    truth.maxCoeff(&widest);
    truth.minCoeff(&narrowest);
    EXPECT_GT(weightOf(frames[size_t(widest)], {"aa", "E", "oh", "ih"}), 0.5f);
    EXPECT_GT(weightOf(frames[size_t(narrowest)], {"sil", "PP", "FF"}), 0.5f);
}

TEST(Avatar, ShippedModelsChannelsFollowTheRealFace) {
    const synth::Model model = synth::Model::load(std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm");
    const auto audio = test::gridAudio("bbaz4n");  // held out
    const synth::SynthResult r = synth::synthesize(model, audio.samples.data(), audio.samples.size(), audio.sampleRate);
    const Eigen::MatrixXf lm = tracked("bbaz4n");
    const synth::FrameRates rates = model.frameRates();
    Eigen::MatrixXf predicted(lm.rows(), 136);
    for (Eigen::Index t = 0; t < lm.rows(); ++t)
        predicted.row(t) = r.landmarks.row(std::min<Eigen::Index>(rates.encoderFrame(t), r.frames() - 1));
    std::vector<Eigen::Index> rows;
    const auto real = channelsOf(lm, &rows);
    const auto all = channelsOf(predicted);
    std::vector<AvatarFrame> synthesised;
    for (Eigen::Index t : rows) synthesised.push_back(all[size_t(t)]);
    EXPECT_GT(eval::pearson(channel(synthesised, -1), channel(real, -1)), 0.7);
    EXPECT_GT(eval::pearson(channel(synthesised, 0), channel(real, 0)), 0.6);
}

TEST(Avatar, ShippedModelsVisemesBeatTheMajorityClassOnAHeldOutFace) {
    const synth::Model model = synth::Model::load(std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm");
    ASSERT_TRUE(model.avatar);
    const Eigen::MatrixXf lm = tracked("bbaz4n");  // held out
    const std::vector<int> truth = labels("bbaz4n", lm.rows());
    std::array<int, synth::kVisemeCount> count{};
    int right = 0, frames = 0;
    Eigen::Matrix<float, 1, 136> row;
    for (Eigen::Index t = 0; t < lm.rows(); ++t) {
        if (!lm.row(t).allFinite()) continue;
        row = lm.row(t);
        const AvatarFrame f = synth::avatarFrame(*model.avatar, row.data());
        const int top = int(std::max_element(f.visemes.begin(), f.visemes.end()) - f.visemes.begin());
        right += top == truth[size_t(t)];
        ++count[size_t(truth[size_t(t)])];
        ++frames;
    }
    const int majority = *std::max_element(count.begin(), count.end());
    // A regression that learned nothing names the majority class (sil) everywhere or worse.
    EXPECT_GT(right, majority) << right << " right, majority " << majority << " of " << frames;
}

TEST(Avatar, CalibrationRoundTripsAndIsValidatedOnLoad) {
    io::Container c;
    calibration().save(c, "avatar/");
    const auto back = synth::AvatarCalibration::load(c, "avatar/");
    EXPECT_EQ(back.rest, calibration().rest);
    EXPECT_EQ(back.high, calibration().high);
    EXPECT_EQ(back.visemeWeights, calibration().visemeWeights);
    Eigen::VectorXf inverted = calibration().high;
    inverted[0] = calibration().low[0] - 1;
    c.putVector("avatar/high", inverted);
    EXPECT_THROW(synth::AvatarCalibration::load(c, "avatar/"), io::FormatError);
    EXPECT_THROW(synth::AvatarCalibration::fromTracked({tracked("bbaz4n").topRows(30)}, {std::vector<int>(30, 0)}),
                 std::invalid_argument);
    EXPECT_THROW(synth::AvatarCalibration::fromTracked({tracked("bbaz4n")}, {std::vector<int>(30, 0)}),
                 std::invalid_argument);  // labels for another number of frames
}
