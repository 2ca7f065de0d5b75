// `mouthpiece info FILE`: what a container file holds.
#include <cstdio>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "io/container.hpp"

namespace mp::cli {

int cmdInfo(int argc, char** argv) {
    Args args("info", "Print the metadata and the arrays (name, dtype, shape) of a mouthpiece file.");
    args.positional("FILE", "a model (.mpm), AAM or corpus file");
    if (!args.parse(argc, argv)) return 0;
    const auto c = io::Container::load(args.get("FILE"));
    std::printf("metadata:\n");
    for (const auto& [k, v] : c.allMeta()) std::printf("  %s = %s\n", k.c_str(), v.c_str());
    std::printf("arrays:\n");
    for (const auto& [name, a] : c.arrays()) {
        std::printf("  %-40s %-4s [", name.c_str(), io::dtypeName(a.dtype));
        for (size_t i = 0; i < a.shape.size(); ++i)
            std::printf("%s%llu", i ? ", " : "", static_cast<unsigned long long>(a.shape[i]));
        std::printf("]\n");
    }
    return 0;
}

}  // namespace mp::cli
