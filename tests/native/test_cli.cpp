// The `mouthpiece` command line: every subcommand's options parsed, good and
// bad, without running anything; and --help describing every option.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <functional>
#include <memory>

#include "cli/avatar_export.hpp"
#include "cli/command_line.hpp"
#include "io/atomic_file.hpp"
#include "test_paths.hpp"

using mp::cli::CommandLine;

namespace {

// A fresh command line that has parsed `line` (the words after `mouthpiece`).
std::unique_ptr<CommandLine> parse(const std::string& line) {
    auto commandLine = std::make_unique<CommandLine>();
    commandLine->app().parse(line, false);
    return commandLine;
}

// The message of the CLI::ParseError that parsing `line` throws; empty if it parses.
std::string parseError(const std::string& line) {
    try {
        parse(line);
    } catch (const CLI::ParseError& e) {
        return e.what();
    }
    return "";
}

// Expects parsing `line` to fail with a message containing `needle`.
void expectRefused(const std::string& line, const std::string& needle) {
    const std::string error = parseError(line);
    EXPECT_NE(error.find(needle), std::string::npos) << "'" << line << "' gave: '" << error << "'";
}

}  // namespace

TEST(Cli, InfoTakesOneFile) {
    const auto c = parse("info models/grid-s1.mpm");
    EXPECT_EQ(c->chosen(), "info");
    EXPECT_EQ(c->info.file, "models/grid-s1.mpm");
    expectRefused("info", "FILE is required");
    expectRefused("info a b", "b");
}

TEST(Cli, TrainFillsTheTrainingOptions) {
    const auto d = parse("train c.corpus --aam a.aam -o m.mpm");
    EXPECT_EQ(d->chosen(), "train");
    const mp::train::TrainOptions defaults;
    EXPECT_EQ(d->train.training.sgplvm.latentDim, defaults.sgplvm.latentDim);
    EXPECT_EQ(d->train.training.sgplvm.numInducing, defaults.sgplvm.numInducing);
    EXPECT_EQ(d->train.training.channels, defaults.channels);
    EXPECT_EQ(d->train.training.future, defaults.future);
    EXPECT_TRUE(d->train.training.sgplvm.dynamics);
    EXPECT_FALSE(d->train.training.vtln);
    EXPECT_EQ(d->train.approx, "fitc");
    EXPECT_EQ(d->train.first, 0);

    const auto c = parse(
        "train c.corpus --aam a.aam --output=m.mpm --clips list.txt --first 5 --latent 4 --approx dtc --inducing 50 "
        "--dyn-inducing 20 --channels 32 --blocks 3 --future 3 --epochs 4 --dropout 0.2 --vtln --iterations 7 "
        "--hmm-states 30 --seed 9 --threads 1 --voices-dir tts --voices v.txt --voice-fraction 0.25 --no-dynamics");
    const mp::train::TrainOptions& t = c->train.training;
    const mp::gp::SgplvmConfig& g = t.sgplvm;
    EXPECT_EQ(c->train.corpus, "c.corpus");
    EXPECT_EQ(c->train.aam, "a.aam");
    EXPECT_EQ(c->train.output, "m.mpm");
    EXPECT_EQ(c->train.clipsFile, "list.txt");
    EXPECT_EQ(c->train.first, 5);
    EXPECT_EQ(g.latentDim, 4);
    EXPECT_EQ(c->train.approx, "dtc");
    EXPECT_EQ(g.numInducing, 50);
    EXPECT_EQ(g.dynamicsInducing, 20);
    EXPECT_EQ(t.channels, 32);
    EXPECT_EQ(t.blocks, 3);
    EXPECT_EQ(t.future, 3);
    EXPECT_EQ(t.epochs, 4);
    EXPECT_DOUBLE_EQ(t.dropout, 0.2);
    EXPECT_TRUE(t.vtln);
    EXPECT_EQ(g.maxIterations, 7);
    EXPECT_EQ(t.hmmStates, 30);
    EXPECT_EQ(t.seed, 9u);
    EXPECT_EQ(t.threads, 1);
    EXPECT_EQ(c->train.voicesDir, "tts");
    EXPECT_EQ(c->train.voicesFile, "v.txt");
    EXPECT_DOUBLE_EQ(t.voiceFraction, 0.25);
    EXPECT_FALSE(g.dynamics);

    expectRefused("train c.corpus -o m.mpm", "--aam is required");
    expectRefused("train c.corpus --aam a.aam", "--output is required");
    expectRefused("train --aam a.aam -o m.mpm", "CORPUS is required");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --latent 0", "--latent: must be >= 1, got 0");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --latent two", "--latent: expects a number, got 'two'");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --future 9", "--future");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --voices v.txt", "--voices-dir");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --approx svgp", "--approx");
    expectRefused("train c.corpus --aam a.aam -o m.mpm --inducng 3", "--inducng");
}

TEST(Cli, SynthNeedsSomethingToWriteAndStreamsFromTheEncoder) {
    const auto d = parse("synth m.mpm in.wav --params p.csv");
    EXPECT_EQ(d->synth.model, "m.mpm");
    EXPECT_EQ(d->synth.input, "in.wav");
    EXPECT_EQ(d->synth.paramsCsv, "p.csv");
    EXPECT_EQ(d->synth.init, "bc");
    EXPECT_FALSE(d->synth.stream);
    EXPECT_EQ(d->synth.iterations, 0);

    const auto c = parse(
        "synth m.mpm in.mpg -o out.mp4 --side-by-side in.mpg --landmarks lm.csv --init hmm --iterations 20");
    EXPECT_EQ(c->synth.video, "out.mp4");
    EXPECT_EQ(c->synth.render.sideBySidePath, "in.mpg");
    EXPECT_EQ(c->synth.landmarksCsv, "lm.csv");
    EXPECT_EQ(c->synth.init, "hmm");
    EXPECT_EQ(c->synth.iterations, 20);
    EXPECT_TRUE(parse("synth m.mpm in.wav --params p.csv --stream")->synth.stream);

    expectRefused("synth m.mpm in.wav", "nothing to write");
    expectRefused("synth m.mpm in.wav --params p.csv --init viterbi", "--init");
    expectRefused("synth m.mpm in.wav --params p.csv --init hmm --stream", "excludes");
    expectRefused("synth m.mpm in.wav --blendshapes b.txt", "--blendshapes: write OUT.csv (Live Link Face) or OUT.json");
    EXPECT_EQ(parse("synth m.mpm in.wav --blendshapes B.JSON")->synth.blendshapes, "B.JSON");
    expectRefused("synth m.mpm in.wav --params p.csv --iterations -2", "--iterations: must be in 0..1000");
    expectRefused("synth m.mpm in.wav --params p.csv --iterations 2147483648", "--iterations: must be in 0..1000");
    expectRefused("synth m.mpm in.wav --params p.csv --side-by-side v.mpg", "--output");
    expectRefused("synth m.mpm --params p.csv", "IN is required");
    EXPECT_EQ(parse("synth m.mpm in.wav -o out.mp4 --face me.mpf")->synth.face, "me.mpf");
}

TEST(Cli, FaceTakesAPictureAndAnOutput) {
    const auto f = parse("face me.jpg -o me.mpf");
    EXPECT_EQ(f->face.input, "me.jpg");
    EXPECT_EQ(f->face.output, "me.mpf");
    expectRefused("face me.jpg", "--output is required");
    expectRefused("face -o me.mpf", "IN is required");
}

TEST(Cli, LandmarksAndCorpusShareTheTrackerOptions) {
    const auto l = parse("landmarks v.mpg -o lm.csv --max-reuse 1 --full-detect");
    EXPECT_EQ(l->landmarks.video, "v.mpg");
    EXPECT_EQ(l->landmarks.output, "lm.csv");
    EXPECT_EQ(l->landmarks.tracker.maxBoxReuse, 1);
    EXPECT_FALSE(l->landmarks.tracker.searchNearPrevious);
    EXPECT_TRUE(parse("landmarks v.mpg -o lm.csv")->landmarks.tracker.searchNearPrevious);
    expectRefused("landmarks v.mpg", "--output is required");
    expectRefused("landmarks v.mpg -o lm.csv --max-reuse -1", "--max-reuse: must be >= 0");

    const auto c = parse("corpus a.mpg b.mpg -o out.corpus --cache dir --max-gap 2 --max-reuse 0 --mfcc kaldi -v");
    EXPECT_EQ(c->corpus.videos, (std::vector<std::string>{"a.mpg", "b.mpg"}));
    EXPECT_EQ(c->corpus.output, "out.corpus");
    EXPECT_EQ(c->corpus.build.cacheDir, "dir");
    EXPECT_EQ(c->corpus.build.maxGap, 2);
    EXPECT_EQ(c->corpus.build.tracker.maxBoxReuse, 0);
    EXPECT_EQ(c->corpus.build.mfccPreset, "kaldi");
    EXPECT_TRUE(c->corpus.verbose);
    const auto d = parse("corpus a.mpg -o out.corpus");
    EXPECT_EQ(d->corpus.build.cacheDir, "");  // CORPUS.cache, decided when running
    EXPECT_EQ(d->corpus.build.mfccPreset, "model");
    EXPECT_FALSE(d->corpus.verbose);
    expectRefused("corpus -o out.corpus", "VIDEO is required");
    expectRefused("corpus a.mpg -o out.corpus --mfcc htk", "--mfcc");
    expectRefused("corpus a.mpg -o out.corpus --max-gap -3", "--max-gap: must be >= 0");
}

TEST(Cli, MfccAndRender) {
    const auto m = parse("mfcc in.wav -o f.csv --preset kaldi");
    EXPECT_EQ(m->mfcc.input, "in.wav");
    EXPECT_EQ(m->mfcc.output, "f.csv");
    EXPECT_EQ(m->mfcc.preset, "kaldi");
    EXPECT_EQ(parse("mfcc in.wav -o f.csv")->mfcc.preset, "model");
    expectRefused("mfcc in.wav -o f.csv --preset htk", "--preset");
    expectRefused("mfcc in.wav", "--output is required");

    const auto r = parse("render a.aam p.csv -o out.mp4 --audio in.wav --side-by-side v.mpg --fps 30");
    EXPECT_EQ(r->render.model, "a.aam");
    EXPECT_EQ(r->render.paramsCsv, "p.csv");
    EXPECT_EQ(r->render.output, "out.mp4");
    EXPECT_EQ(r->render.render.audioPath, "in.wav");
    EXPECT_EQ(r->render.render.sideBySidePath, "v.mpg");
    EXPECT_EQ(r->render.render.fps, 30);
    EXPECT_EQ(parse("render a.aam p.csv -o out.mp4")->render.render.fps, 25);
    expectRefused("render a.aam p.csv -o out.mp4 --fps 0", "--fps: must be > 0");
    expectRefused("render a.aam -o out.mp4", "PARAMS is required");
}

TEST(Cli, AamSubcommands) {
    const auto t = parse(
        "aam train c.corpus -o a.aam --train-list l.txt --variance 0.9 --texture-variance 0.99 --texture-size 48 "
        "--texture-frames 100 --basis-bits 16");
    EXPECT_EQ(t->chosen(), "aam train");
    EXPECT_EQ(t->aamTrain.corpus, "c.corpus");
    EXPECT_EQ(t->aamTrain.listFile, "l.txt");
    EXPECT_EQ(t->aamTrain.variance, 0.9);
    EXPECT_FALSE(t->aamTrain.shapeVariance);
    EXPECT_EQ(*t->aamTrain.textureVariance, 0.99);
    EXPECT_EQ(t->aamTrain.training.aam.textureWidth, 48);
    EXPECT_EQ(t->aamTrain.training.textureFrames, 100);
    EXPECT_EQ(t->aamTrain.training.aam.basisBits, 16);
    EXPECT_EQ(parse("aam train c.corpus -o a.aam")->aamTrain.variance, 0.95);
    expectRefused("aam train c.corpus -o a.aam --clips a,b --train-list l.txt", "excludes");
    expectRefused("aam train c.corpus -o a.aam --variance 1.5", "--variance: must be in (0, 1]");
    expectRefused("aam train c.corpus -o a.aam --shape-variance 0", "--shape-variance: must be in (0, 1]");
    expectRefused("aam train c.corpus -o a.aam --texture-frames 2", "--texture-frames: must be >= 3");
    expectRefused("aam train c.corpus -o a.aam --basis-bits 12", "--basis-bits");

    const auto i = parse("aam interior m.mpm c.corpus -o m2.mpm --clips a,b --exemplars 12");
    EXPECT_EQ(i->chosen(), "aam interior");
    EXPECT_EQ(i->aamInterior.model, "m.mpm");
    EXPECT_EQ(i->aamInterior.corpus, "c.corpus");
    EXPECT_EQ(i->aamInterior.output, "m2.mpm");
    EXPECT_EQ(i->aamInterior.clipIds, "a,b");
    EXPECT_EQ(i->aamInterior.exemplars, 12);
    EXPECT_EQ(parse("aam interior m.mpm c.corpus -o m2.mpm")->aamInterior.exemplars, 12);
    expectRefused("aam interior m.mpm c.corpus -o m2.mpm --exemplars 1", "--exemplars");
    expectRefused("aam interior m.mpm c.corpus", "--output is required");

    const auto f = parse("aam fit a.aam v.mpg --landmarks lm.csv -o p.csv --method project --shapes s.csv");
    EXPECT_EQ(f->chosen(), "aam fit");
    EXPECT_EQ(f->aamFit.video, "v.mpg");
    EXPECT_EQ(f->aamFit.landmarksCsv, "lm.csv");
    EXPECT_EQ(f->aamFit.method, "project");
    EXPECT_EQ(f->aamFit.shapesCsv, "s.csv");
    EXPECT_EQ(parse("aam fit a.aam v.mpg --landmarks lm.csv -o p.csv")->aamFit.method, "fit");
    expectRefused("aam fit a.aam v.mpg -o p.csv", "--landmarks is required");
    expectRefused("aam fit a.aam v.mpg --landmarks lm.csv -o p.csv --method guess", "--method");

    const auto p = parse("aam project a.aam c.corpus -o c2.corpus --max-sd 0 --centre none --method fit");
    EXPECT_EQ(p->aamProject.maxSd, 0);
    EXPECT_EQ(p->aamProject.centre, "none");
    EXPECT_EQ(p->aamProject.method, "fit");
    const auto pd = parse("aam project a.aam c.corpus -o c2.corpus");
    EXPECT_EQ(pd->aamProject.maxSd, 8);
    EXPECT_EQ(pd->aamProject.centre, "clip");
    EXPECT_EQ(pd->aamProject.method, "project");
    expectRefused("aam project a.aam c.corpus -o c2.corpus --centre session", "--centre");
    expectRefused("aam project a.aam c.corpus -o c2.corpus --max-sd -1", "--max-sd: must be >= 0");

    const auto e = parse("aam eval a.aam c.corpus --clips x,y --no-fit");
    EXPECT_EQ(e->aamEval.clipIds, "x,y");
    EXPECT_TRUE(e->aamEval.noFit);
    EXPECT_EQ(parse("aam eval a.aam c.corpus --list l.txt")->aamEval.listFile, "l.txt");
    expectRefused("aam eval a.aam c.corpus", "give the held-out clips");
    expectRefused("aam eval a.aam c.corpus --clips x --list l.txt", "excludes");

    const auto g = parse("aam grid a.aam c.corpus --clip bbaf2n -o g.png --frames 3 --full");
    EXPECT_EQ(g->aamGrid.clip, "bbaf2n");
    EXPECT_EQ(g->aamGrid.frames, 3);
    EXPECT_TRUE(g->aamGrid.full);
    expectRefused("aam grid a.aam c.corpus -o g.png", "--clip is required");
    expectRefused("aam grid a.aam c.corpus --clip x -o g.png --frames 0", "--frames: must be >= 1");

    expectRefused("aam", "a subcommand is required, one of: train, interior, fit, project, eval, grid");
    expectRefused("aam paint a.aam", "paint");
}

TEST(Cli, EvalResolvesItsInputsAndChecksTheProtocol) {
    const std::string dir = mp::test::tempPath("cli-corpus-dir");
    std::filesystem::create_directories(dir + "/aam");
    mp::io::writeFileAtomic(dir + "/grid-s1-aam.corpus", std::string());
    mp::io::writeFileAtomic(dir + "/aam/grid-s1.aam", std::string());

    const auto d = parse("eval --corpus-dir " + dir + " -o out");
    EXPECT_EQ(d->eval.corpus, dir + "/grid-s1-aam.corpus");
    EXPECT_EQ(d->eval.aam, dir + "/aam/grid-s1.aam");
    EXPECT_EQ(d->eval.strangers, "");  // no grid-multi-aam.corpus there
    const mp::experiment::ProtocolConfig& dc = d->eval.config;
    EXPECT_EQ(dc.runs, 10);
    EXPECT_EQ(dc.trainCount, 50u);
    EXPECT_EQ(dc.testCount, 20u);
    EXPECT_EQ(dc.seed, 1u);
    EXPECT_EQ(dc.methods, mp::experiment::protocolMethodNames());
    EXPECT_EQ(dc.sgplvm.sgplvm.numInducing, 100);
    EXPECT_EQ(dc.sgplvm.sgplvm.dynamicsInducing, 50);
    EXPECT_EQ(dc.refineIterations, 20);

    const auto c = parse(
        "eval --corpus c.corpus --aam a.aam --strangers s.corpus --out o --runs 3 --train 10 --test 5 --seed 4 "
        "--methods ridge,knn --sgplvm-iterations 5 --inducing 9 --dyn-inducing 8 --latent 3 --hmm-states 40 "
        "--refine 2 --min-segment 4");
    const mp::experiment::ProtocolConfig& cc = c->eval.config;
    EXPECT_EQ(c->eval.corpus, "c.corpus");
    EXPECT_EQ(c->eval.strangers, "s.corpus");
    EXPECT_EQ(c->eval.out, "o");
    EXPECT_EQ(cc.runs, 3);
    EXPECT_EQ(cc.trainCount, 10u);
    EXPECT_EQ(cc.testCount, 5u);
    EXPECT_EQ(cc.seed, 4u);
    EXPECT_EQ(cc.methods, (std::vector<std::string>{"ridge", "knn"}));
    EXPECT_EQ(cc.sgplvm.sgplvm.maxIterations, 5);
    EXPECT_EQ(cc.sgplvm.sgplvm.numInducing, 9);
    EXPECT_EQ(cc.sgplvm.sgplvm.dynamicsInducing, 8);
    EXPECT_EQ(cc.sgplvm.sgplvm.latentDim, 3);
    EXPECT_EQ(cc.sgplvm.hmmStates, 40);
    EXPECT_EQ(cc.refineIterations, 2);
    EXPECT_EQ(cc.sgplvm.minSegment, 4);

    expectRefused("eval --corpus c.corpus --aam a.aam", "--out is required");
    expectRefused("eval -o out", "missing --corpus");
    expectRefused("eval --corpus c.corpus -o out", "missing --aam");
    expectRefused("eval --corpus-dir " + dir + " --corpus c.corpus -o out", "excludes");
    expectRefused("eval --corpus-dir " + dir + "/none -o out", "does not exist");
    expectRefused("eval --corpus c.corpus --aam a.aam -o out --methods ridge,telepathy", "unknown method 'telepathy'");
    expectRefused("eval --corpus c.corpus --aam a.aam -o out --train 1", "--train: must be >= 2");
    expectRefused("eval --corpus c.corpus --aam a.aam -o out --runs 0", "--runs: must be >= 1");
    std::filesystem::remove_all(dir);
}

TEST(Cli, EverySubcommandIsKnownAndUnknownOnesAreRefused) {
    expectRefused("", "a subcommand is required, one of: train, synth, face, info");
    expectRefused("paint x", "paint");
    CommandLine commandLine;
    std::vector<std::string> names;
    for (const CLI::App* sub : commandLine.app().get_subcommands({})) names.push_back(sub->get_name());
    EXPECT_EQ(names, (std::vector<std::string>{"train", "synth", "face", "info", "landmarks", "corpus", "mfcc", "aam", "render",
                                                "eval"}));
}

TEST(Cli, HelpDescribesEveryOptionWithItsRuleAndDefault) {
    CommandLine commandLine;
    std::function<void(const CLI::App&)> check = [&](const CLI::App& app) {
        for (const CLI::Option* opt : app.get_options())
            EXPECT_FALSE(opt->get_description().empty()) << app.get_name() << " " << opt->get_name();
        for (const CLI::App* sub : app.get_subcommands({})) {
            EXPECT_FALSE(sub->get_description().empty()) << sub->get_name();
            check(*sub);
        }
    };
    check(commandLine.app());
    const std::string train = commandLine.app().get_subcommand("train")->help();
    EXPECT_NE(train.find("--latent Q"), std::string::npos) << train;
    EXPECT_NE(train.find("latent dimension (the encoder's bottleneck) (>= 1; default 8)"), std::string::npos) << train;
    EXPECT_NE(train.find("-o,--output MODEL.mpm (required)"), std::string::npos) << train;
    EXPECT_NE(train.find("GP approximation (exact|dtc|fitc; default fitc)"), std::string::npos) << train;
    const std::string eval = commandLine.app().get_subcommand("eval")->help();
    EXPECT_NE(eval.find("not with --corpus"), std::string::npos) << eval;
    // --help asks for help: parsing stops with CLI::CallForHelp.
    EXPECT_THROW(parse("aam project --help"), CLI::CallForHelp);
}

// The avatar channels' files: Live Link Face's CSV layout at 60 rows per
// second (each row the nearest 100 Hz frame), and JSON at the synthesis rate.
TEST(Cli, AvatarChannelsAreWrittenAsLiveLinkCsvAndJson) {
    std::vector<mp::synth::AvatarFrame> frames(150);  // 1.5 s at 100 fps
    for (size_t t = 0; t < frames.size(); ++t) {
        frames[t].blendshapes[0] = float(t) / 150.0f;  // jawOpen
        frames[t].visemes[10] = 1.0f;                   // aa
    }
    const std::string csv = mp::test::tempPath("channels.csv"), json = mp::test::tempPath("channels.json");
    mp::cli::writeAvatarChannels(csv, frames, 100.0);
    std::ifstream in(csv);
    std::string header, line;
    std::getline(in, header);
    EXPECT_EQ(std::count(header.begin(), header.end(), ','), 62);  // Timecode, BlendShapeCount, 61 values
    EXPECT_EQ(header.rfind("Timecode,BlendShapeCount,EyeBlinkLeft,", 0), 0u);
    const auto jawColumn = [&] {
        std::stringstream h(header);
        std::string name;
        for (int k = 0; std::getline(h, name, ','); ++k)
            if (name == "JawOpen") return k;
        return -1;
    }();
    ASSERT_GT(jawColumn, 1);
    int rows = 0;
    std::string last;
    while (std::getline(in, line)) {
        last = line;
        std::stringstream r(line);
        std::string cell;
        for (int k = 0; k <= jawColumn; ++k) std::getline(r, cell, ',');
        const size_t nearest = size_t(std::lround(rows / 60.0 * 100.0));
        EXPECT_NEAR(std::stof(cell), frames[std::min(nearest, frames.size() - 1)].blendshapes[0], 1e-4) << line;
        ++rows;
    }
    EXPECT_EQ(rows, 90);
    EXPECT_EQ(last.rfind("00:00:01:29.000,61,", 0), 0u);  // the last row's timecode

    mp::cli::writeAvatarChannels(json, frames, 100.0);
    std::ifstream j(json);
    const std::string text((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("\"blendshapeNames\""), std::string::npos);
    EXPECT_NE(text.find("\"aa\": 1.0"), std::string::npos);
    EXPECT_THROW(mp::cli::writeAvatarChannels(mp::test::tempPath("channels.txt"), frames, 100.0), std::invalid_argument);
    EXPECT_THROW(mp::cli::writeAvatarChannels(csv, {}, 100.0), std::invalid_argument);
}
