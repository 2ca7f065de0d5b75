#pragma once
// `mouthpiece aam train|interior|fit|project|eval|grid`: the Active Appearance Model.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "face/corpus_aam.hpp"

namespace mp::cli {

struct AamTrainArgs {
    std::string corpus, output;
    std::string clipIds, listFile;  // which clips (default: all)
    double variance = 0.95;         // every PCA, unless overridden below
    std::optional<double> shapeVariance, textureVariance, combinedVariance;
    face::CorpusTrainOptions training;
};

struct AamInteriorArgs {
    std::string model, corpus, output;
    std::string clipIds, listFile;  // which clips (default: all)
    int exemplars = 12;
};

struct AamFitArgs {
    std::string model, video, landmarksCsv, output, shapesCsv;
    std::string method = "fit";
};

struct AamProjectArgs {
    std::string model, corpus, output;
    std::string method = "project";
    double maxSd = 8;
    std::string centre = "clip";
};

struct AamEvalArgs {
    std::string model, corpus;
    std::string clipIds, listFile;  // the held-out clips, one way or the other
    bool noFit = false;
};

struct AamGridArgs {
    std::string model, corpus, clip, output;
    int frames = 6;
    bool full = false;
};

void defineAamTrain(CLI::App& app, AamTrainArgs& args);
void defineAamInterior(CLI::App& app, AamInteriorArgs& args);
void defineAamFit(CLI::App& app, AamFitArgs& args);
void defineAamProject(CLI::App& app, AamProjectArgs& args);
void defineAamEval(CLI::App& app, AamEvalArgs& args);
void defineAamGrid(CLI::App& app, AamGridArgs& args);
int runAamTrain(const AamTrainArgs& args);
int runAamInterior(const AamInteriorArgs& args);
int runAamFit(const AamFitArgs& args);
int runAamProject(const AamProjectArgs& args);
int runAamEval(const AamEvalArgs& args);
int runAamGrid(const AamGridArgs& args);

}  // namespace mp::cli
