#pragma once
// `mouthpiece train CORPUS --aam AAM -o MODEL.mpm`: the model file (front
// end, encoder, shared GP-LVM, AAM) from the clips' recordings.
#include <string>

#include <CLI/CLI.hpp>

#include "train/train_model.hpp"

namespace mp::cli {

struct TrainArgs {
    std::string corpus, aam, output;
    std::string clipsFile, clipIds;  // which clips (default: all)
    long first = 0;                  // keep only the first N selected clips (0: all)
    std::string approx = gp::approxName(gp::SgplvmConfig{}.approx);
    std::string voicesDir;           // text-to-speech voices of the clips (tools/tts_voices.py)
    std::string voicesFile;          // which of them to train on: the "train" voices listed there
    std::string alignmentsDir;       // word alignments of the clips (ID.align): the avatar channels' visemes
    std::string dictionary;          // the pronouncing dictionary for them
    train::TrainOptions training;    // the rest of the settings, defaults as the library's
};

void defineTrain(CLI::App& app, TrainArgs& args);
int runTrain(const TrainArgs& args);

}  // namespace mp::cli
