#pragma once
// The `mouthpiece` command line: one CLI11 subcommand per stage of the
// pipeline, each filling its own arguments struct. Parsing is kept apart
// from running, so tests parse every subcommand without running anything.
#include <functional>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/cmd_aam.hpp"
#include "cli/cmd_corpus.hpp"
#include "cli/cmd_eval.hpp"
#include "cli/cmd_face.hpp"
#include "cli/cmd_info.hpp"
#include "cli/cmd_landmarks.hpp"
#include "cli/cmd_mfcc.hpp"
#include "cli/cmd_render.hpp"
#include "cli/cmd_synth.hpp"
#include "cli/cmd_train.hpp"

namespace mp::cli {

class CommandLine {
public:
    CommandLine();
    CommandLine(const CommandLine&) = delete;
    CommandLine& operator=(const CommandLine&) = delete;

    // Parse with app().parse(...); it throws CLI::ParseError for a bad
    // command line (CLI::CallForHelp for --help).
    CLI::App& app() { return app_; }
    // After parsing: the subcommand given, e.g. "train" or "aam project"; empty if none.
    std::string chosen() const;
    // Runs the subcommand given on its arguments; its exit status.
    int run() const;

    // What parsing filled in, one struct per subcommand.
    InfoArgs info;
    TrainArgs train;
    SynthArgs synth;
    FaceArgs face;
    LandmarksArgs landmarks;
    CorpusArgs corpus;
    MfccArgs mfcc;
    AamTrainArgs aamTrain;
    AamInteriorArgs aamInterior;
    AamFitArgs aamFit;
    AamProjectArgs aamProject;
    AamEvalArgs aamEval;
    AamGridArgs aamGrid;
    RenderArgs render;
    EvalArgs eval;

private:
    template <class Args>
    void add(CLI::App& parent, const std::string& name, const std::string& summary, Args& args,
             void (*define)(CLI::App&, Args&), int (*run)(const Args&));
    const CLI::App* deepest() const;

    CLI::App app_;
    std::map<const CLI::App*, std::function<int()>> runs_;
};

}  // namespace mp::cli
