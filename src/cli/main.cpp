// `mouthpiece`: one command with a subcommand per stage of the pipeline.
#include <cstdio>
#include <exception>
#include <string>

#include "cli/command_line.hpp"
#include "cli/usage_error.hpp"
#include "distributed/mpi_world.hpp"

namespace {

// "mouthpiece train: --output is required\n(see: mouthpiece train --help)"
void printUsageError(const std::string& command, const char* message) {
    const std::string name = command.empty() ? "mouthpiece" : "mouthpiece " + command;
    std::fprintf(stderr, "%s: %s\n(see: %s --help)\n", name.c_str(), message, name.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    mp::cli::CommandLine commandLine;
    CLI::App& app = commandLine.app();
    if (argc < 2) {
        std::fputs(app.help().c_str(), stderr);
        return 2;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);  // the help of the subcommand given, on stdout
    } catch (const CLI::ParseError& e) {
        printUsageError(commandLine.chosen(), e.what());
        return 2;
    }
    if (mp::distributed::launchedByMpirun() && commandLine.chosen() != "train") {
        // K copies of any other command would race on the same outputs.
        printUsageError(commandLine.chosen(), "only `train` runs under mpirun (its SGPLVM fit across the ranks)");
        return 2;
    }
    try {
        return commandLine.run();
    } catch (const mp::cli::UsageError& e) {
        printUsageError(commandLine.chosen(), e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mouthpiece %s: error: %s\n", commandLine.chosen().c_str(), e.what());
        return 1;
    }
}
