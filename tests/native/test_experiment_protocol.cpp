// The evaluation protocol end to end on real data, reduced: a corpus of 8
// GRID s1 clips built here (dlib landmarks), a small AAM trained on them, the
// clips projected onto it, then one run of every method (a small model file
// trained from the clips' audio among them) on 6 training and 2 test clips,
// with 2 clips of other speakers as strangers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "experiment/protocol_runner.hpp"
#include "experiment/report.hpp"
#include "face/corpus_aam.hpp"
#include "face/corpus_builder.hpp"
#include "io/atomic_file.hpp"
#include "test_paths.hpp"

namespace {

using mp::experiment::Json;
using mp::experiment::numberOf;

std::string gridMulti(const std::string& id) { return mp::test::sharedDir() + "/data/grid-multi/" + id + ".mpg"; }

mp::io::Corpus buildCorpus(const std::vector<std::string>& videos) {
    mp::face::CorpusBuildOptions options;
    options.cacheDir = mp::test::tempPath("eval-protocol-landmarks");
    mp::face::CorpusBuildReport report;
    return mp::face::buildCorpus(videos, options, report);
}

void project(mp::io::Corpus& corpus, const mp::aam::AamModel& aam) {
    for (auto& clip : corpus.clips)
        clip.aam = mp::face::clipParams(aam, clip, mp::face::readVideoFrames(clip.source),
                                       mp::face::ParamSource::Projection, nullptr);
}

struct Fixture {
    mp::io::Corpus corpus, strangers;
    mp::aam::AamModel aam;
};

const Fixture& fixture() {
    static const Fixture f = [] {
        Fixture f;
        std::vector<std::string> videos;
        for (const char* id : {"bbaf2n", "bbaf3s", "bbaf4p", "bbaf5a", "bbal6n", "bbal7s", "bbal9a", "bbas1s"})
            videos.push_back(mp::test::gridS1(id));
        f.corpus = buildCorpus(videos);
        f.strangers = buildCorpus({gridMulti("brbk7n"), gridMulti("lbax4n")});
        mp::face::CorpusTrainOptions options;
        options.textureFrames = 300;
        options.backgroundFrames = 8;
        std::vector<std::string> ids;
        for (const auto& c : f.corpus.clips) ids.push_back(c.id);
        f.aam = mp::face::trainFromCorpus(f.corpus, ids, options);
        project(f.corpus, f.aam);
        project(f.strangers, f.aam);
        return f;
    }();
    return f;
}

mp::experiment::ProtocolConfig reducedConfig() {
    mp::experiment::ProtocolConfig c;
    c.runs = 1;
    c.trainCount = 6;
    c.testCount = 2;
    c.sgplvm.sgplvm.maxIterations = 200;
    c.sgplvm.sgplvm.numInducing = 40;
    c.sgplvm.sgplvm.dynamicsInducing = 20;
    c.sgplvm.epochs = 10;
    c.sgplvm.channels = 32;
    c.sgplvm.hmmStates = 100;
    c.refineIterations = 20;
    return c;
}

std::string readText(const std::string& path) {
    const auto bytes = mp::io::readFile(path);
    return std::string(bytes.begin(), bytes.end());
}

}  // namespace

TEST(EvalProtocol, ReducedProtocolOnRealClips) {
    const Fixture& f = fixture();
    ASSERT_EQ(f.corpus.clips.size(), 8u);
    const auto config = reducedConfig();
    const std::string out = mp::test::tempPath("eval-protocol-out");
    std::filesystem::remove_all(out);
    int updates = 0;
    const mp::experiment::ProtocolInputs inputs{f.corpus, f.aam, &f.strangers};
    auto write = [&](const std::vector<mp::experiment::RunResult>& runs) {
        ++updates;
        const Json results = mp::experiment::resultsJson(runs, config);
        mp::io::writeFileAtomic(out + "/results.json", mp::experiment::jsonText(results));
        mp::io::writeFileAtomic(out + "/report.html", mp::experiment::reportHtml({runs, config, results.at("summary"),
                                                                                 f.corpus, f.aam, &f.strangers}));
    };
    const auto runs = mp::experiment::runProtocol(inputs, config, out, write);
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(updates, 1);

    // results.json: the split, every method with every metric.
    const Json results = Json::parse(readText(out + "/results.json"));
    const Json& run = results.at("runs")[0];
    EXPECT_EQ(run.at("seed").get<int>(), 1);
    ASSERT_EQ(run.at("train").size(), 6u);
    ASSERT_EQ(run.at("test").size(), 2u);
    for (const auto& t : run.at("test"))
        for (const auto& tr : run.at("train")) EXPECT_NE(t, tr);
    const Json& m = run.at("methods");
    ASSERT_EQ(m.size(), mp::experiment::protocolMethodNames().size());
    for (const auto& name : mp::experiment::protocolMethodNames())
        for (const auto& metric : mp::experiment::protocolMetricNames()) {
            if (name == "mean" && metric == "mouth_corr") continue;
            EXPECT_TRUE(std::isfinite(numberOf(m.at(name).at(metric)))) << name << " " << metric;
        }
    auto score = [&](const char* method, const char* metric) { return numberOf(m.at(method).at(metric)); };

    // Real properties: a mouth that does not move has no correlation (null);
    // regression from speech beats it, and every speech-driven method follows
    // the tracked mouth. (With 6 training clips the SGPLVM does not beat the
    // mean face on rms_aam -- measured 119.4 vs 111.9 for A -- so that is left
    // to the full protocol.)
    EXPECT_TRUE(m.at("mean").at("mouth_corr").is_null());
    EXPECT_LT(score("ridge", "rms_aam"), score("mean", "rms_aam"));
    EXPECT_LT(score("ridge", "lmd_px"), score("mean", "lmd_px"));
    for (const char* method : {"ridge", "sgplvm-a", "sgplvm-b", "sgplvm-bc", "voice-puppetry"})
        EXPECT_GT(score(method, "mouth_corr"), 0.3) << method;
    // Landmarks are compared at the AAM's reference pose: errors of a pixel or two, not head motion.
    for (const auto& name : mp::experiment::protocolMethodNames())
        EXPECT_LT(score(name.c_str(), "lmd_px"), 5.0) << name;

    // Summary: the protocol settings, mean per method, paired tests undefined with one run.
    const Json& summary = results.at("summary");
    EXPECT_EQ(summary.at("protocol").at("sgplvm").at("iterations").get<int>(), 200);
    EXPECT_DOUBLE_EQ(numberOf(summary.at("methods").at("ridge").at("rms_aam").at("mean")), score("ridge", "rms_aam"));
    EXPECT_TRUE(summary.at("paired_tests").at("sgplvm-a vs voice-puppetry").at("rms_aam").at("t_test_p").is_null());
    // Strangers: scored by run 0's methods; a still face never correlates.
    const Json& strangers = summary.at("strangers").at("methods");
    EXPECT_EQ(strangers.size(), m.size());
    EXPECT_TRUE(strangers.at("mean").at("mouth_corr").is_null());
    EXPECT_TRUE(std::isfinite(numberOf(strangers.at("ridge").at("mouth_corr"))));

    // The report stands alone: charts inline, frames as data URIs, nothing fetched.
    const std::string html = readText(out + "/report.html");
    EXPECT_NE(html.find("<svg"), std::string::npos);
    EXPECT_NE(html.find("src='data:image/png;base64,"), std::string::npos);
    EXPECT_EQ(html.find("src='http"), std::string::npos);
    EXPECT_EQ(html.find("<link"), std::string::npos);
    EXPECT_EQ(html.find("<script"), std::string::npos);
    EXPECT_NE(html.find("not comparable"), std::string::npos);

    // Resuming: the finished run is loaded, not redone.
    const std::string runFile = out + "/runs/run-00.json";
    const auto stamp = std::filesystem::last_write_time(runFile);
    updates = 0;
    const auto again = mp::experiment::runProtocol(inputs, config, out, write);
    EXPECT_EQ(std::filesystem::last_write_time(runFile), stamp);
    EXPECT_EQ(updates, 1);  // the loaded runs, once
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(again[0].toJson().dump(), runs[0].toJson().dump());
}

TEST(EvalProtocol, SplitsAreSeededDisjointAndReproducible) {
    std::vector<std::string> clips;
    for (int i = 0; i < 30; ++i) clips.push_back("c" + std::to_string(i));
    mp::experiment::ProtocolConfig c;
    c.runs = 3, c.trainCount = 10, c.testCount = 5, c.seed = 7;
    const auto a = mp::experiment::protocolSplits(clips, c);
    ASSERT_EQ(a.size(), 3u);
    for (const auto& s : a) {
        EXPECT_EQ(s.seed, 7u + uint64_t(s.index));
        for (const auto& t : s.test) EXPECT_EQ(std::count(s.train.begin(), s.train.end(), t), 0);
    }
    EXPECT_NE(a[0].train, a[1].train);
    // Run 2 alone, from its own seed, is the same draw.
    c.seed = 9, c.runs = 1;
    EXPECT_EQ(mp::experiment::protocolSplits(clips, c)[0].train, a[2].train);
    c.trainCount = 26;
    EXPECT_THROW(mp::experiment::protocolSplits(clips, c), std::invalid_argument);
}

TEST(EvalProtocol, TheSplitOfASeedIsTheSameOnEveryStandardLibrary) {
    // The draws come from mp::Rng alone (a Fisher-Yates shuffle of splitmix64
    // draws, checked by hand), so these ids hold wherever it is built.
    std::vector<std::string> clips;
    for (int i = 0; i < 30; ++i) clips.push_back("c" + std::to_string(i));
    mp::experiment::ProtocolConfig c;
    c.runs = 2, c.trainCount = 6, c.testCount = 3, c.seed = 1;
    const auto s = mp::experiment::protocolSplits(clips, c);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].train, (std::vector<std::string>{"c9", "c7", "c10", "c12", "c18", "c15"}));
    EXPECT_EQ(s[0].test, (std::vector<std::string>{"c24", "c25", "c3"}));
    EXPECT_EQ(s[1].train, (std::vector<std::string>{"c21", "c29", "c0", "c11", "c27", "c18"}));
    EXPECT_EQ(s[1].test, (std::vector<std::string>{"c28", "c1", "c20"}));
}

TEST(EvalProtocol, BadConfigurationIsNamed) {
    mp::experiment::ProtocolConfig c;
    c.methods = {"ridge", "telepathy"};
    try {
        c.validate();
        FAIL() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("telepathy"), std::string::npos);
    }
    c.methods = {"ridge", "ridge"};
    EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(EvalProtocol, RunRecordsKeepNonFiniteScoresAndDamagedOnesAreRedone) {
    // A score that is not defined (a still mouth's correlation) is written as
    // null and read back as NaN; the record reads back to the same text.
    mp::experiment::RunResult r;
    r.split = {0, 5, {"a", "b\"c"}, {"d"}};
    r.methods = {{"mean", {1.5, 2.0, std::nan(""), 0.25}}};
    r.notes["mean"] = "trained in 1 s";
    r.exampleClip = "d";
    r.examplePredictions["mean"] = Eigen::MatrixXd::Constant(2, 3, 0.125);
    const std::string text = mp::experiment::jsonText(r.toJson());
    EXPECT_NE(text.find("\"mouth_corr\": null"), std::string::npos) << text;
    const auto back = mp::experiment::RunResult::fromJson(Json::parse(text));
    EXPECT_EQ(mp::experiment::jsonText(back.toJson()), text);
    EXPECT_EQ(back.split.train, r.split.train);
    EXPECT_TRUE(std::isnan(back.find("mean")->mouthCorr));
    EXPECT_EQ(back.examplePredictions.at("mean"), r.examplePredictions.at("mean"));

    // Resuming takes a record only for the same split and methods; a damaged
    // one is ignored (the run is done again).
    const std::string path = mp::test::tempPath("run-record.json");
    mp::io::writeFileAtomic(path, text);
    EXPECT_TRUE(mp::experiment::loadFinishedRun(path, r.split, {"mean"}, false));
    EXPECT_FALSE(mp::experiment::loadFinishedRun(path, r.split, {"mean", "ridge"}, false));
    EXPECT_FALSE(mp::experiment::loadFinishedRun(path, r.split, {"mean"}, true));  // no strangers' scores
    for (const std::string& bad : {text.substr(0, text.size() / 2), std::string("{\"index\": 0}")}) {
        mp::io::writeFileAtomic(path, bad);
        EXPECT_FALSE(mp::experiment::loadFinishedRun(path, r.split, {"mean"}, false));
    }
}

TEST(Report, Base64MatchesRfc4648) {
    auto b = [](const std::string& s) { return mp::experiment::base64(std::vector<uint8_t>(s.begin(), s.end())); };
    EXPECT_EQ(b(""), "");
    EXPECT_EQ(b("f"), "Zg==");
    EXPECT_EQ(b("fo"), "Zm8=");
    EXPECT_EQ(b("foo"), "Zm9v");
    EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}
