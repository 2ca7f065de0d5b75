// The neural baselines on real speech: GRID s1 clips made into a corpus here
// (dlib landmarks, cached in the build directory), projected on the shipped
// model's AAM and centred per clip as `mouthpiece aam project` does; the
// comparison's mlp and tcn (log-mel frames every 10 ms) trained on 40
// training clips, scored on 20 held-out clips (models/splits/test.txt)
// against ridge regression (25 Hz, its validated penalty), on mouth-opening
// correlation and RMS.
#include <gtest/gtest.h>

#include <fstream>

#include "eval/evaluate.hpp"
#include "experiment/protocol.hpp"
#include "face/corpus_aam.hpp"
#include "face/corpus_builder.hpp"
#include "host/parallel.hpp"
#include "synth/model.hpp"
#include "train/training_clips.hpp"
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

}  // namespace

TEST(LearnGrid, NeuralBaselinesBeatRidgeOnMouthOpening) {
    const Fixture& f = fixture();
    ASSERT_EQ(f.corpus.clips.size(), 60u);
    // As the protocol does: the model file's front end from the training clips' own audio.
    const auto trainClips = mp::train::loadTrainingClips(f.corpus, f.train, {});
    const auto testClips = mp::train::loadTrainingClips(f.corpus, f.test, {});
    const mp::synth::FrontEndConfig front = mp::train::frontEndOf(trainClips);
    std::vector<mp::eval::EvalSequence> train, test;
    for (const auto& c : trainClips) train.push_back(mp::experiment::evalSequenceOf(c, front, f.aam));
    for (const auto& c : testClips) test.push_back(mp::experiment::evalSequenceOf(c, front, f.aam));
    const mp::eval::LandmarkReconstruction reconstruct = [&](const Eigen::VectorXf& c) {
        return f.aam.shapeFromParams(c);
    };

    auto methods = mp::experiment::comparisonBaselines(1, mp::synth::FrameRates::of(front.fbank, 25), 10);
    const auto r = mp::eval::evaluateMethod(*methods.at("ridge"), train, test, reconstruct);
    std::printf("%-6s rms_aam %.1f  lmd_px %.3f  mouth_corr %.3f  rms_delta %.1f\n", "ridge", r.rmsAam, r.lmdPx,
                r.mouthCorr, r.rmsDelta);
    for (const char* name : {"mlp", "tcn"}) {
        const auto s = mp::eval::evaluateMethod(*methods.at(name), train, test, reconstruct);
        std::printf("%-6s rms_aam %.1f  lmd_px %.3f  mouth_corr %.3f  rms_delta %.1f\n", name, s.rmsAam, s.lmdPx,
                    s.mouthCorr, s.rmsDelta);
        EXPECT_GT(s.mouthCorr, r.mouthCorr) << name;
        EXPECT_LT(s.rmsAam, r.rmsAam) << name;
    }
}
