#pragma once
// Writing a synthesis's avatar channels (synth/avatar.hpp) for other tools,
// the format chosen by the file's extension:
//  - .csv: the layout of Live Link Face's recordings (Timecode,
//    BlendShapeCount and ARKit's 52 blend shapes plus 9 head and eye angles,
//    PascalCase, 60 rows per second), which Unreal and Blender importers
//    read; the channels mouthpiece does not compute (eyes, brows, cheeks,
//    head) are 0;
//  - .json: {fps, blendshapeNames, visemeNames, frames: [{time, mouthOpen,
//    blendshapes: {name: value}, visemes: {name: weight}}]} at the
//    synthesis's own rate, for a three.js page or a script.
// Atomic writes; std::invalid_argument for another extension.
#include <string>
#include <vector>

#include "synth/avatar.hpp"

namespace mp::cli {

// True for a path writeAvatarChannels writes (.csv or .json, any case).
bool isAvatarChannelsPath(const std::string& path);

void writeAvatarChannels(const std::string& path, const std::vector<synth::AvatarFrame>& frames, double fps);

}  // namespace mp::cli
