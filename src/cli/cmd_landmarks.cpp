// `mouthpiece landmarks VIDEO -o OUT.csv`: 68 dlib landmarks per video frame.
#include <chrono>
#include <cstdio>
#include <ctime>

#include "cli/args.hpp"
#include "cli/commands.hpp"
#include "face/landmarks.hpp"
#include "io/landmarks_csv.hpp"

namespace mp::cli {

int cmdLandmarks(int argc, char** argv) {
    Args args("landmarks",
              "Track 68 facial landmarks (dlib, iBUG 300-W order) in every frame of a video and write them as CSV: "
              "header frame,x0,y0,...,x67,y67, pixel coordinates, empty fields for frames without a face.");
    args.positional("VIDEO", "any video ffmpeg reads");
    args.option("output", "OUT.csv", "where to write the landmarks", std::nullopt, 'o');
    args.option("max-reuse", "N", "frames a missed detection may borrow a neighbour's face box from", "3");
    args.flag("full-detect", "run the face detector on the whole frame every time (slower; for comparison)");
    if (!args.parse(argc, argv)) return 0;
    if (!args.has("output")) throw UsageError("missing -o OUT.csv");
    face::TrackerOptions options;
    options.maxBoxReuse = int(args.getInt("max-reuse"));
    if (options.maxBoxReuse < 0) throw UsageError("--max-reuse must be >= 0");
    options.searchNearPrevious = !args.flagSet("full-detect");

    face::FaceTracker tracker(options);
    // Timed apart from loading the model: this is the per-clip cost. CPU time
    // is this process only (not the ffmpeg decoder), so it shows the tracker's
    // own cost even on a busy machine.
    const auto wall0 = std::chrono::steady_clock::now();
    const std::clock_t cpu0 = std::clock();
    const face::LandmarkTrack track = tracker.track(args.get("VIDEO"));
    const double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    for (const auto& n : track.notes) std::fprintf(stderr, "%s\n", n.c_str());
    io::writeLandmarksCsv(args.get("output"), track.points);
    std::fprintf(stderr, "%ld frames: %ld detected, %ld with a reused box, %ld without a face -> %s\n", track.frames(),
                 track.count(face::FrameStatus::Detected), track.count(face::FrameStatus::ReusedBox),
                 track.count(face::FrameStatus::NoFace), args.get("output").c_str());
    std::fprintf(stderr, "tracking took %.3f s wall, %.3f s CPU (%.2f ms CPU per frame)\n", wall, cpu,
                 track.frames() ? 1000 * cpu / double(track.frames()) : 0.0);
    return 0;
}

}  // namespace mp::cli
