#include "cli/cmd_eval.hpp"

#include <cstdio>
#include <filesystem>

#include "cli/option_checks.hpp"
#include "common/text.hpp"
#include "experiment/protocol_runner.hpp"
#include "experiment/report.hpp"
#include "host/parallel.hpp"
#include "io/atomic_file.hpp"

namespace mp::cli {
namespace {

std::string requireFile(const std::string& path, const std::string& what) {
    if (!std::filesystem::is_regular_file(path)) throw CLI::ValidationError(what + " '" + path + "' does not exist");
    return path;
}

// The inputs named by --corpus-dir, each unless given on its own.
void resolveCorpusDir(EvalArgs& args) {
    const std::string& dir = args.corpusDir;
    args.corpus = requireFile(dir + "/" + args.name + "-aam.corpus", "corpus");
    args.aam = requireFile(dir + "/aam/" + args.name + ".aam", "AAM");
    if (args.strangers.empty() && std::filesystem::is_regular_file(dir + "/grid-multi-aam.corpus"))
        args.strangers = dir + "/grid-multi-aam.corpus";
}

}  // namespace

EvalArgs::EvalArgs() {
    // Smaller sparse GPs than a shipped model's: every run trains one.
    config.sgplvm.sgplvm.numInducing = 100;
    config.sgplvm.sgplvm.dynamicsInducing = 50;
    for (const auto& m : config.methods) methods += (methods.empty() ? "" : ",") + m;
}

void defineEval(CLI::App& app, EvalArgs& args) {
    app.footer(
        "Repeated random subsampling (Deena & Galata, sec. 4.3): R runs, each training every method on T clips and "
        "scoring it on S other clips from their audio alone, all methods on the same seeded splits. Writes "
        "OUT/results.json (per run: seed, clips, each method's rms_aam, lmd_px, mouth_corr, rms_delta; summary: "
        "mean and std, paired t and Wilcoxon tests of SGPLVM A and B against every other method) and OUT/report.html "
        "(self-contained). Finished runs are kept in OUT/runs/; rerunning the same command resumes. Runs go in "
        "parallel on $MOUTHPIECE_THREADS (default: all) cores.");
    experiment::ProtocolConfig& c = args.config;
    gp::SgplvmConfig& g = c.sgplvm.sgplvm;
    CLI::Option* corpus =
        app.add_option("--corpus", args.corpus, "corpus with AAM parameters (mouthpiece aam project); audio is read from each clip's source")
            ->type_name("FILE");
    CLI::Option* aam =
        app.add_option("--aam", args.aam, "the AAM the corpus parameters come from (an AAM or model file)")
            ->type_name("AAM");
    app.add_option("--corpus-dir", args.corpusDir,
                   "instead of --corpus and --aam: the directory the pipeline writes its outputs to (e.g. out/), "
                   "holding NAME-aam.corpus, aam/NAME.aam and optionally grid-multi-aam.corpus (strangers)")
        ->type_name("DIR")
        ->excludes(corpus)
        ->excludes(aam);
    app.add_option("--name", args.name, "corpus name inside --corpus-dir")->type_name("NAME");
    app.add_option("--strangers", args.strangers,
                   "clips of other speakers (with parameters projected onto the same AAM), scored with run 0's models")
        ->type_name("CORPUS");
    app.add_option("-o,--out", args.out, "output directory")->type_name("OUT")->required();
    app.add_option("--runs", c.runs, "random train/test splits")->type_name("R")->check(atLeast(1));
    app.add_option("--train", c.trainCount, "training clips per run")->type_name("T")->check(atLeast(2));
    app.add_option("--test", c.testCount, "test clips per run (disjoint from the training clips)")
        ->type_name("S")
        ->check(atLeast(1));
    app.add_option("--seed", c.seed, "run r draws its clips and seeds its methods with N + r")
        ->type_name("N")
        ->check(atLeast(0));
    app.add_option("--methods", args.methods,
                   "comma-separated, from sgplvm-a, sgplvm-b (the paper's initialisations, refined), sgplvm-bc (the "
                   "back-constraint alone), voice-puppetry, mean, energy, ridge, knn, mlp, tcn")
        ->type_name("LIST");
    app.add_option("--sgplvm-iterations", g.maxIterations, "SGPLVM joint optimisation iterations")
        ->type_name("N")
        ->check(atLeast(0));
    app.add_option("--inducing", g.numInducing, "inducing points per SGPLVM observation GP")
        ->type_name("M")
        ->check(atLeast(1));
    app.add_option("--dyn-inducing", g.dynamicsInducing, "inducing points of the SGPLVM dynamics GP")
        ->type_name("M")
        ->check(atLeast(1));
    app.add_option("--latent", g.latentDim, "SGPLVM latent dimension")->type_name("Q")->check(atLeast(1));
    app.add_option("--hmm-states", c.sgplvm.hmmStates, "training latent points kept as Viterbi states (SGPLVM B)")
        ->type_name("K")
        ->check(atLeast(1));
    app.add_option("--refine", c.refineIterations, "eq. 9 refinement iterations at synthesis")
        ->type_name("N")
        ->check(atLeast(0));
    app.add_option("--epochs", c.sgplvm.epochs, "training epochs of the model's encoder")
        ->type_name("N")
        ->check(atLeast(1));
    app.add_option("--min-segment", c.sgplvm.minSegment, "shorter runs of usable training frames are left out")
        ->type_name("F")
        ->check(atLeast(1));
    app.callback([&args] {
        if (!args.corpusDir.empty()) resolveCorpusDir(args);
        if (args.corpus.empty()) throw CLI::ValidationError("missing --corpus FILE (or --corpus-dir DIR)");
        if (args.aam.empty()) throw CLI::ValidationError("missing --aam AAM");
        args.config.methods = splitTrimmed(args.methods, ',');
        try {
            args.config.validate();
        } catch (const std::invalid_argument& e) {
            throw CLI::ValidationError(e.what());
        }
    });
}

int runEval(const EvalArgs& args) {
    const io::Corpus corpus = io::loadCorpus(args.corpus);
    const aam::AamModel aam = aam::AamModel::load(args.aam);
    std::optional<io::Corpus> strangers;
    if (!args.strangers.empty()) strangers = io::loadCorpus(args.strangers);
    const std::string& out = args.out;
    const experiment::ProtocolConfig& config = args.config;
    std::fprintf(stderr, "eval: %s (%zu clips), AAM %s (%d parameters)%s, %u threads -> %s\n", args.corpus.c_str(),
                 corpus.clips.size(), args.aam.c_str(), aam.paramCount(),
                 strangers ? (", strangers " + args.strangers).c_str() : "", workerCount(), out.c_str());

    const experiment::ProtocolInputs inputs{corpus, aam, strangers ? &*strangers : nullptr};
    auto write = [&](const std::vector<experiment::RunResult>& runs) {
        const experiment::Json results = experiment::resultsJson(runs, config);
        io::writeFileAtomic(out + "/results.json", experiment::jsonText(results));
        const experiment::ReportInputs report{runs, config, results.at("summary"), corpus, aam, inputs.strangers};
        io::writeFileAtomic(out + "/report.html", experiment::reportHtml(report));
    };
    const auto runs = experiment::runProtocol(inputs, config, out, write);
    write(runs);
    std::printf("%zu runs -> %s/results.json, %s/report.html\n", runs.size(), out.c_str(), out.c_str());
    return 0;
}

}  // namespace mp::cli
