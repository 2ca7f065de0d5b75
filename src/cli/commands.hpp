#pragma once
// Every subcommand of `mouthpiece`: one function each, defined in cmd_<name>.cpp.
// argv starts after the subcommand's name.
namespace mp::cli {

int cmdInfo(int argc, char** argv);
int cmdTrain(int argc, char** argv);
int cmdSynth(int argc, char** argv);
int cmdLandmarks(int argc, char** argv);
int cmdCorpus(int argc, char** argv);
int cmdMfcc(int argc, char** argv);
int cmdAam(int argc, char** argv);
int cmdRender(int argc, char** argv);
int cmdEval(int argc, char** argv);

}  // namespace mp::cli
