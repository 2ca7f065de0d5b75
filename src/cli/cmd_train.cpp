#include "cli/cmd_train.hpp"

#include <cstdio>
#include <optional>

#include "cli/clip_list.hpp"
#include "cli/option_checks.hpp"
#include "cli/usage_error.hpp"
#include "common/duration.hpp"
#include "distributed/mpi_world.hpp"
#include "host/progress.hpp"
#include "train/ranked_sgplvm.hpp"
#include "train/training_clips.hpp"
#include "train/viseme_labels.hpp"

namespace mp::cli {

void defineTrain(CLI::App& app, TrainArgs& args) {
    app.footer(
        "Trains a model file (.mpm) from corpus clips: the log-mel front end and its live normaliser, the encoder "
        "(a causal convolutional network from 10 ms audio frames to the latent space, pre-trained through a "
        "read-out of the AAM parameters, with vocal tract length perturbation and, with --voices-dir, text-to-"
        "speech voices saying the same sentences), then the shared GP-LVM on the encoder's latent points (GPs to "
        "the audio and the AAM parameters, GP dynamics) and the articulation gain.");
    train::TrainOptions& t = args.training;
    gp::SgplvmConfig& cfg = t.sgplvm;
    app.add_option("CORPUS", args.corpus, "a corpus with AAM parameters (mouthpiece corpus + mouthpiece aam project)")
        ->required();
    app.add_option("--aam", args.aam, "the AAM the corpus parameters come from")->type_name("AAM")->required();
    app.add_option("-o,--output", args.output, "model file to write")->type_name("MODEL.mpm")->required();
    app.add_option("--clips", args.clipsFile, "train on the clip ids listed in FILE (one per line)")
        ->type_name("FILE");
    app.add_option("--clip-ids", args.clipIds, "train on these clip ids")->type_name("A,B,...");
    app.add_option("--first", args.first, "keep only the first N selected clips (0: all)")
        ->type_name("N")
        ->check(atLeast(0));
    CLI::Option* dir =
        app.add_option("--voices-dir", args.voicesDir, "text-to-speech voices of the clips (VOICES_DIR/VOICE/ID.wav)")
            ->type_name("DIR");
    app.add_option("--voices", args.voicesFile, "train on the voices this file gives the role 'train'")
        ->type_name("FILE")
        ->needs(dir);
    CLI::Option* alignments =
        app.add_option("--alignments", args.alignmentsDir,
                       "word alignments of the clips (DIR/ID.align, GRID's): the avatar channels, whose visemes "
                       "are learned from them (without: a model without avatar channels)")
            ->type_name("DIR");
    args.dictionary = train::kDebianCmuDictionary;
    app.add_option("--dictionary", args.dictionary, "pronouncing dictionary for the alignments' words (CMU format)")
        ->type_name("FILE")
        ->needs(alignments)
        ->capture_default_str();
    app.add_option("--voice-fraction", t.voiceFraction, "share of training copies spoken by a voice")
        ->type_name("F")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--latent", cfg.latentDim, "latent dimension (the encoder's bottleneck)")
        ->type_name("Q")
        ->check(atLeast(1));
    app.add_option("--channels", t.channels, "encoder channels")->type_name("C")->check(atLeast(1));
    app.add_option("--blocks", t.blocks, "encoder residual blocks (dilations 1, 2, 4, ...)")
        ->type_name("B")
        ->check(atLeast(1));
    app.add_option("--future", t.future, "encoder look-ahead in 10 ms frames (adds F x 10 ms latency)")
        ->type_name("F")
        ->check(CLI::Range(0, 8));
    app.add_option("--epochs", t.epochs, "encoder training epochs")->type_name("N")->check(atLeast(1));
    app.add_option("--dropout", t.dropout, "encoder dropout")->type_name("P")->check(CLI::Range(0.0, 0.95));
    app.add_flag("--vtln", t.vtln, "add online vocal tract length normalisation to the front end");
    app.add_option("--approx", args.approx, "GP approximation")
        ->type_name("KIND")
        ->check(parsedBy(gp::parseApprox, "exact|dtc|fitc"));
    app.add_option("--inducing", cfg.numInducing, "inducing points per observation GP")
        ->type_name("M")
        ->check(atLeast(1));
    app.add_option("--dyn-inducing", cfg.dynamicsInducing, "inducing points of the dynamics GP")
        ->type_name("M")
        ->check(atLeast(1));
    app.add_option("--iterations", cfg.maxIterations, "SGPLVM optimisation iterations")
        ->type_name("N")
        ->check(atLeast(0));
    app.add_option("--hmm-states", t.hmmStates, "training latent points kept as Viterbi states")
        ->type_name("K")
        ->check(atLeast(1));
    app.add_option("--threads", t.threads, "libtorch threads")->type_name("N")->check(atLeast(1));
    app.add_option("--seed", t.seed, "random seed (training is reproducible)")->type_name("S")->check(atLeast(0));
    app.add_flag_callback("--no-dynamics", [&cfg] { cfg.dynamics = false; }, "train without the GP dynamics prior");
}

namespace {

int train(const TrainArgs& args, const distributed::MpiWorld* world) {
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const auto ids = selectClips(corpus, args.clipsFile, args.clipIds, args.first);
    const aam::AamModel aam = aam::AamModel::load(args.aam);

    train::TrainOptions opt = args.training;
    opt.sgplvm.approx = gp::parseApprox(args.approx);
    opt.sgplvm.seed = opt.seed;
    if (world) opt.fitSgplvm = train::fitOnRanks(*world);
    try {
        opt.validate();
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    train::VoiceSources voices;
    voices.directory = args.voicesDir;
    if (!args.voicesFile.empty()) voices.voices = train::voicesWithRole(args.voicesFile, "train");

    std::fprintf(stderr, "reading %zu clips with %zu text-to-speech voices\n", ids.size(), voices.voices.size());
    Progress reading("reading clips", ids.size());
    auto clips = train::loadTrainingClips(corpus, ids, voices, [&] { reading.advance(); });
    reading.finish();
    if (!args.alignmentsDir.empty())
        train::labelVisemes(clips, args.alignmentsDir, train::Pronunciations::load(args.dictionary),
                            synth::Model::kVideoFps);

    train::TrainProgress progress;
    progress.stage = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
    progress.epoch = [](int epoch, int epochs, double trainLoss, double validationLoss, double eta) {
        std::fprintf(stderr, "epoch %3d/%d  loss %.4f  validation %.4f  eta %s\n", epoch, epochs, trainLoss,
                     validationLoss, formatDuration(eta).c_str());
    };
    progress.sgplvmIteration = [](const gp::IterationInfo& it) {
        if (it.iteration % 10 == 0 || it.iteration == it.maxIterations)
            std::fprintf(stderr, "SGPLVM %4d/%d  objective %.6g  |grad| %.3g  eta %s\n", it.iteration,
                         it.maxIterations, it.objective, it.gradNorm, formatDuration(it.etaSeconds).c_str());
    };
    synth::Model model = train::trainModel(clips, aam, opt, progress);
    model.info["attribution"] =
        "Trained on the GRID audio-visual corpus (Cooke, Barker, Cunningham and Shao 2006, J. Acoust. Soc. Am. "
        "120(5):2421-2424), CC BY 4.0";
    std::string names;
    for (const auto& v : voices.voices) names += (names.empty() ? "" : ",") + v;
    if (!names.empty()) model.info["training_voices"] = names;
    model.save(args.output);
    std::fprintf(stderr, "%s frames, final objective %s -> %s\n", model.info["training_frames"].c_str(),
                 model.info["final_objective"].c_str(), args.output.c_str());
    return 0;
}

}  // namespace

// Under `mpirun -np K`, rank 0 trains and the others join the SGPLVM's fit
// (train/ranked_sgplvm.hpp); a failure on any rank ends them all.
int runTrain(const TrainArgs& args) {
    if (!distributed::launchedByMpirun()) return train(args, nullptr);
    const distributed::MpiWorld world;
    try {
        if (world.rank() == 0) return train(args, &world);
        train::serveSgplvmRank(world);
        return 0;
    } catch (const std::exception& e) {
        if (world.size() == 1) throw;
        std::fprintf(stderr, "mouthpiece train: rank %d of %d: error: %s\n", world.rank(), world.size(), e.what());
        distributed::MpiWorld::abortAll(1);
    }
}

}  // namespace mp::cli
