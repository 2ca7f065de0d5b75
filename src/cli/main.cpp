// `mouthpiece`: one command with a subcommand per stage of the pipeline.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli/args.hpp"
#include "cli/commands.hpp"

namespace {

struct Command {
    const char* name;
    const char* summary;
    int (*run)(int, char**);
};

const Command kCommands[] = {
    {"train", "corpus -> shared GP-LVM model file (.mpm)", mp::cli::cmdTrain},
    {"synth", "speech -> AAM parameters and landmarks with a trained model", mp::cli::cmdSynth},
    {"info", "print the metadata and arrays of a model, AAM or corpus file", mp::cli::cmdInfo},
    {"landmarks", "track 68 facial landmarks in a video and write them as CSV", mp::cli::cmdLandmarks},
    {"corpus", "build a training corpus (landmarks + MFCC per clip) from videos", mp::cli::cmdCorpus},
    {"mfcc", "compute MFCC features of an audio or video file (CSV)", mp::cli::cmdMfcc},
    {"aam", "Active Appearance Model: train, fit, project a corpus, evaluate", mp::cli::cmdAam},
    {"render", "render AAM parameters as video (H.264, audio muxed in)", mp::cli::cmdRender},
    {"eval", "evaluation protocol: methods on random train/test splits -> results.json, report.html", mp::cli::cmdEval},
};

void printUsage(FILE* f) {
    std::fprintf(f,
                 "mouthpiece: speech-driven facial animation (shared GP-LVM)\n\n"
                 "usage: mouthpiece COMMAND [ARGS...]   (mouthpiece COMMAND --help for details)\n\n"
                 "commands:\n");
    for (const auto& c : kCommands) std::fprintf(f, "  %-10s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        printUsage(stderr);
        return 2;
    }
    const std::string name = argv[1];
    if (name == "--help" || name == "-h" || name == "help") {
        printUsage(stdout);
        return 0;
    }
    for (const auto& c : kCommands) {
        if (name != c.name) continue;
        try {
            return c.run(argc - 2, argv + 2);
        } catch (const mp::cli::UsageError& e) {
            std::fprintf(stderr, "mouthpiece %s: %s\n(see: mouthpiece %s --help)\n", c.name, e.what(), c.name);
            return 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "mouthpiece %s: error: %s\n", c.name, e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "mouthpiece: unknown command '%s'\n\n", name.c_str());
    printUsage(stderr);
    return 2;
}
