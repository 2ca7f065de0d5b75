// The neural baselines on real speech: GRID s1 clips made into a corpus here
// (dlib landmarks, cached in the build directory; MFCC at 25 Hz), projected
// on the shipped model's AAM and centred per clip as `mouthpiece aam project`
// does; mlp and tcn trained on 40 training clips as the protocol cuts them,
// scored on 20 held-out clips (models/splits/test.txt) against ridge
// regression with its validated penalty, on mouth-opening correlation.
#include <gtest/gtest.h>

#include <fstream>

#include "aam/shape.hpp"
#include "eval/baselines.hpp"
#include "eval/evaluate.hpp"
#include "face/corpus_aam.hpp"
#include "face/corpus_builder.hpp"
#include "host/parallel.hpp"
#include "learn/regressors.hpp"
#include "synth/front_end.hpp"
#include "synth/model.hpp"
#include "synth/train.hpp"
#include "test_paths.hpp"

namespace {

// The first n clip ids of a split file (comments skipped).
std::vector<std::string> splitIds(const std::string& file, size_t n) {
    std::ifstream in(std::string(MP_SOURCE_DIR) + "/models/splits/" + file);
    std::vector<std::string> ids;
    for (std::string line; ids.size() < n && std::getline(in, line);)
        if (!line.empty() && line[0] != '#') ids.push_back(line);
    return ids;
}

struct Fixture {
    mp::io::Corpus corpus;
    mp::aam::AamModel aam;
    std::vector<std::string> train, test;
};

const Fixture& fixture() {
    static const Fixture f = [] {
        Fixture f;
        f.train = splitIds("train.txt", 40);
        f.test = splitIds("test.txt", 20);
        std::vector<std::string> videos;
        for (const auto* ids : {&f.train, &f.test})
            for (const auto& id : *ids) videos.push_back(mp::test::gridS1(id));
        mp::face::CorpusBuildOptions options;
        options.cacheDir = mp::test::tempPath("learn-grid-landmarks");
        mp::face::CorpusBuildReport report;
        f.corpus = mp::face::buildCorpus(videos, options, report);
        f.aam = mp::synth::Model::load(std::string(MP_SOURCE_DIR) + "/models/grid-s1.mpm").aam;
        mp::parallelFor(f.corpus.clips.size(), [&](size_t i) {
            auto& clip = f.corpus.clips[i];
            clip.aam = mp::face::clipParams(f.aam, clip, mp::face::readVideoFrames(clip.source),
                                            mp::face::ParamSource::Projection, nullptr);
            mp::face::flagImplausibleFrames(f.aam, clip, 8);
            mp::face::centreOnClipMean(clip);
        });
        return f;
    }();
    return f;
}

// As the protocol scores a test clip: running-CMVN audio, tracked landmarks
// brought to the AAM's reference pose.
mp::eval::EvalSequence testSequence(const mp::io::CorpusClip& clip, const mp::audio::RunningCmvnParams& cmvn,
                                    const mp::aam::AamModel& aam) {
    mp::eval::EvalSequence s;
    s.audio = mp::synth::normalizeRaw(clip.mfcc, cmvn).cast<double>();
    s.visual = clip.aam.cast<double>();
    s.landmarks = clip.landmarks.cast<double>();
    for (Eigen::Index t = 0; t < clip.frames(); ++t) {
        if (!clip.usable[size_t(t)]) continue;
        const mp::aam::Shape tracked = clip.landmarks.row(t).transpose();
        s.landmarks.row(t) = mp::aam::alignSimilarity(tracked, aam.meanShape()).apply(tracked).cast<double>().transpose();
    }
    s.usable = clip.usable;
    return s;
}

}  // namespace

TEST(LearnGrid, NeuralBaselinesBeatRidgeOnMouthOpening) {
    const Fixture& f = fixture();
    ASSERT_EQ(f.corpus.clips.size(), 60u);
    const auto cmvn = mp::synth::cmvnPrior(f.corpus, f.train);
    const auto seqs = mp::synth::trainingSequences(f.corpus, f.train, cmvn, 10);
    std::vector<mp::eval::EvalSequence> train(seqs.audio.size()), test;
    for (size_t i = 0; i < train.size(); ++i)
        train[i].audio = seqs.audio[i].cast<double>(), train[i].visual = seqs.visual[i].cast<double>();
    for (const auto& id : f.test) test.push_back(testSequence(*f.corpus.find(id), cmvn, f.aam));
    const mp::eval::LandmarkReconstruction reconstruct = [&](const Eigen::VectorXf& c) {
        return f.aam.shapeFromParams(c);
    };

    auto ridge = mp::eval::makeValidatedRidge();
    const auto r = mp::eval::evaluateMethod(*ridge, train, test, reconstruct);
    std::printf("%-6s rms_aam %.1f  lmd_px %.3f  mouth_corr %.3f  rms_delta %.1f  (%d training frames)\n", "ridge",
                r.rmsAam, r.lmdPx, r.mouthCorr, r.rmsDelta, seqs.frames);
    for (auto options : {mp::learn::mlpOptions(), mp::learn::tcnOptions()}) {
        mp::learn::NeuralRegressor net(options);
        const auto s = mp::eval::evaluateMethod(net, train, test, reconstruct);
        std::printf("%-6s rms_aam %.1f  lmd_px %.3f  mouth_corr %.3f  rms_delta %.1f  (best epoch %d of %zu, %.0f s)\n",
                    net.name().c_str(), s.rmsAam, s.lmdPx, s.mouthCorr, s.rmsDelta, net.training().bestEpoch,
                    net.training().history.size(), net.training().seconds);
        EXPECT_GT(s.mouthCorr, r.mouthCorr) << net.name();
        EXPECT_LT(s.rmsAam, r.rmsAam) << net.name();
    }
}
