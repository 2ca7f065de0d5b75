#include "media/video_writer.hpp"

#include <stdexcept>
#include <vector>

#include "media/subprocess.hpp"

namespace mp::media {

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, const std::string& audioPath)
    : path_(path), width_(width), height_(height) {
    // yuv420p (what players expect) needs even sizes.
    if (width <= 0 || height <= 0 || width % 2 || height % 2)
        throw std::invalid_argument("VideoWriter: frame size must be even, got " + std::to_string(width) + "x" +
                                    std::to_string(height));
    std::vector<std::string> argv = {"ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
                                     "-s", std::to_string(width) + "x" + std::to_string(height), "-r",
                                     std::to_string(fps), "-i", "pipe:0"};
    // "file:" on every path: ffmpeg would otherwise read "a:b.mp4" as protocol "a"
    // (and "concat:/x.wav" as another file's contents).
    if (!audioPath.empty()) argv.insert(argv.end(), {"-i", "file:" + audioPath, "-map", "0:v:0", "-map", "1:a:0", "-c:a", "aac",
                                                     "-b:a", "128k", "-shortest"});
    argv.insert(argv.end(), {"-c:v", "libx264", "-preset", "medium", "-crf", "18", "-pix_fmt", "yuv420p",
                             "-movflags", "+faststart", "file:" + path});
    ffmpeg_ = std::make_unique<Subprocess>(argv, Subprocess::Pipe::Stdin);
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::write(const uint8_t* rgb, int width, int height) {
    if (width != width_ || height != height_)
        throw std::invalid_argument("VideoWriter: the frame is " + std::to_string(width) + "x" +
                                    std::to_string(height) + " but " + std::to_string(width_) + "x" +
                                    std::to_string(height_) + " RGB was expected");
    if (!ffmpeg_->write(rgb, size_t(width) * size_t(height) * 3))
        throw std::runtime_error("ffmpeg stopped taking frames for '" + path_ + "' (see its message above)");
}

void VideoWriter::finish() {
    if (ffmpeg_->wait() != 0) throw std::runtime_error("ffmpeg failed writing '" + path_ + "' (see its message above)");
}

}  // namespace mp::media
