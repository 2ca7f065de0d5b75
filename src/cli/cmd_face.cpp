#include "cli/cmd_face.hpp"

#include <cstdio>

#include "face/face_builder.hpp"

namespace mp::cli {

void defineFace(CLI::App& app, FaceArgs& args) {
    app.footer(
        "Makes a face file from a photo (PNG, JPEG, ...: one person, frontal, mouth closed or slightly open) or a "
        "video of one person talking to the camera (the frame with the lips most nearly closed is taken). "
        "`mouthpiece synth MODEL IN --face FACE.mpf` and the web API then draw that face with any model's speech "
        "motion.");
    app.add_option("IN", args.input, "a photo or a video")->required();
    app.add_option("-o,--output", args.output, "where to write the face")->type_name("FACE.mpf")->required();
}

int runFace(const FaceArgs& args) {
    face::FaceTracker tracker;
    face::FaceReport report;
    synth::Face face = face::faceFromFile(args.input, tracker, report);
    face.info["input"] = args.input.substr(args.input.find_last_of('/') + 1);
    face.save(args.output);
    std::fprintf(stderr, "%s\n%dx%d face image -> %s\n", report.summary().c_str(), face.image.width,
                 face.image.height, args.output.c_str());
    return 0;
}

}  // namespace mp::cli
