#include "cli/command_line.hpp"

#include <memory>

#include "cli/option_checks.hpp"

namespace mp::cli {
namespace {

// One of `app`'s subcommands must follow. (CLI11's own require_subcommand
// would report a mistyped one as missing, before naming the word it did not
// know.)
void requireSubcommand(CLI::App& app) {
    app.require_subcommand(0, 1);
    app.callback([&app] {
        if (!app.get_subcommands().empty()) return;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + sub->get_name();
        throw CLI::RequiredError("a subcommand is required, one of: " + names, CLI::ExitCodes::RequiredError);
    });
}

}  // namespace

CommandLine::CommandLine() : app_("mouthpiece: speech-driven facial animation (shared GP-LVM)", "mouthpiece") {
    app_.formatter(std::make_shared<HelpFormatter>());
    app_.option_defaults()->always_capture_default();
    add(app_, "train", "corpus -> shared GP-LVM model file (.mpm)", train, defineTrain, runTrain);
    add(app_, "synth", "speech -> AAM parameters and landmarks with a trained model", synth, defineSynth, runSynth);
    add(app_, "face", "a photo or video of a person -> a face file (.mpf) any model can drive", face, defineFace,
        runFace);
    add(app_, "info", "print the metadata and arrays of a model, AAM or corpus file", info, defineInfo, runInfo);
    add(app_, "landmarks", "track 68 facial landmarks in a video and write them as CSV", landmarks, defineLandmarks,
        runLandmarks);
    add(app_, "corpus", "build a training corpus (landmarks + MFCC per clip) from videos", corpus, defineCorpus,
        runCorpus);
    add(app_, "mfcc", "compute MFCC features of an audio or video file (CSV)", mfcc, defineMfcc, runMfcc);
    CLI::App* aam = app_.add_subcommand(
        "aam", "Active Appearance Model: train, add the mouth interior, fit, project a corpus, evaluate");
    add(*aam, "train", "train an AAM on a corpus", aamTrain, defineAamTrain, runAamTrain);
    add(*aam, "interior", "add the inside of the mouth, from a corpus's frames, to an AAM or model", aamInterior,
        defineAamInterior, runAamInterior);
    add(*aam, "fit", "AAM parameters of a video's frames from its landmarks", aamFit, defineAamFit, runAamFit);
    add(*aam, "project", "add AAM parameters to every clip of a corpus", aamProject, defineAamProject, runAamProject);
    add(*aam, "eval", "held-out figures of an AAM", aamEval, defineAamEval, runAamEval);
    add(*aam, "grid", "image grid: real frames and their reconstructions", aamGrid, defineAamGrid, runAamGrid);
    add(app_, "render", "render AAM parameters as video (H.264, audio muxed in)", render, defineRender, runRender);
    add(app_, "eval", "evaluation protocol: methods on random train/test splits -> results.json, report.html", eval,
        defineEval, runEval);
    requireSubcommand(*aam);
    requireSubcommand(app_);
}

template <class Args>
void CommandLine::add(CLI::App& parent, const std::string& name, const std::string& summary, Args& args,
                      void (*define)(CLI::App&, Args&), int (*run)(const Args&)) {
    CLI::App* sub = parent.add_subcommand(name, summary);
    define(*sub, args);
    runs_[sub] = [run, &args] { return run(args); };
}

const CLI::App* CommandLine::deepest() const {
    const CLI::App* a = &app_;
    while (!a->get_subcommands().empty()) a = a->get_subcommands().front();
    return a;
}

std::string CommandLine::chosen() const {
    std::string name;
    for (const CLI::App* a = deepest(); a != &app_; a = a->get_parent())
        name = a->get_name() + (name.empty() ? "" : " " + name);
    return name;
}

int CommandLine::run() const {
    const auto it = runs_.find(deepest());
    if (it == runs_.end()) throw std::logic_error("CommandLine::run: no subcommand was parsed");
    return it->second();
}

}  // namespace mp::cli
