#include "cli/avatar_export.hpp"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "experiment/json.hpp"
#include "io/atomic_file.hpp"

namespace mp::cli {

namespace {

// Live Link Face's columns after Timecode and BlendShapeCount, in its order.
constexpr std::array<const char*, 61> kLiveLinkColumns = {
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft", "EyeSquintLeft",
    "EyeWideLeft", "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight", "EyeLookOutRight", "EyeLookUpRight",
    "EyeSquintRight", "EyeWideRight", "JawForward", "JawRight", "JawLeft", "JawOpen", "MouthClose", "MouthFunnel",
    "MouthPucker", "MouthRight", "MouthLeft", "MouthSmileLeft", "MouthSmileRight", "MouthFrownLeft",
    "MouthFrownRight", "MouthDimpleLeft", "MouthDimpleRight", "MouthStretchLeft", "MouthStretchRight",
    "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper", "MouthPressLeft", "MouthPressRight",
    "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft", "MouthUpperUpRight", "BrowDownLeft",
    "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft", "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft",
    "CheekSquintRight", "NoseSneerLeft", "NoseSneerRight", "TongueOut", "HeadYaw", "HeadPitch", "HeadRoll",
    "LeftEyeYaw", "LeftEyePitch", "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};
constexpr int kLiveLinkFps = 60;

std::string extensionOf(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    std::string e = dot == std::string::npos ? "" : path.substr(dot + 1);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

std::string liveLinkCsv(const std::vector<synth::AvatarFrame>& frames, double fps) {
    std::array<int, synth::kBlendshapeCount> column{};  // our channel -> its Live Link column
    for (int b = 0; b < synth::kBlendshapeCount; ++b) {
        std::string pascal = synth::kBlendshapeNames[size_t(b)];
        pascal[0] = char(std::toupper(static_cast<unsigned char>(pascal[0])));
        column[size_t(b)] = -1;
        for (size_t k = 0; k < kLiveLinkColumns.size(); ++k)
            if (pascal == kLiveLinkColumns[k]) column[size_t(b)] = int(k);
        if (column[size_t(b)] < 0) throw std::logic_error("no Live Link column for " + pascal);
    }
    std::string out = "Timecode,BlendShapeCount";
    for (const char* c : kLiveLinkColumns) out += std::string(",") + c;
    out += "\n";
    const double seconds = double(frames.size()) / fps;
    const long rows = std::lround(std::floor(seconds * kLiveLinkFps));
    char buf[64];
    for (long r = 0; r < rows; ++r) {
        const auto& f = frames[std::min(frames.size() - 1, size_t(std::lround(double(r) / kLiveLinkFps * fps)))];
        std::array<float, kLiveLinkColumns.size()> values{};
        for (int b = 0; b < synth::kBlendshapeCount; ++b) values[size_t(column[size_t(b)])] = f.blendshapes[size_t(b)];
        const long s = r / kLiveLinkFps;
        std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld:%02ld.000,%zu", s / 3600, s / 60 % 60, s % 60,
                      r % kLiveLinkFps, kLiveLinkColumns.size());
        out += buf;
        for (float v : values) {
            std::snprintf(buf, sizeof buf, ",%.4f", v);
            out += buf;
        }
        out += "\n";
    }
    return out;
}

std::string channelsJson(const std::vector<synth::AvatarFrame>& frames, double fps) {
    experiment::Json j;
    j["fps"] = fps;
    j["blendshapeNames"] = synth::kBlendshapeNames;
    j["visemeNames"] = synth::kVisemeNames;
    auto rounded = [](float v) { return std::round(double(v) * 1e4) / 1e4; };
    experiment::Json list = experiment::Json::array();
    for (size_t t = 0; t < frames.size(); ++t) {
        experiment::Json f, b, v;
        f["time"] = rounded(float(double(t) / fps));
        f["mouthOpen"] = rounded(frames[t].mouthOpen);
        for (int k = 0; k < synth::kBlendshapeCount; ++k)
            b[synth::kBlendshapeNames[size_t(k)]] = rounded(frames[t].blendshapes[size_t(k)]);
        for (int k = 0; k < synth::kVisemeCount; ++k)
            v[synth::kVisemeNames[size_t(k)]] = rounded(frames[t].visemes[size_t(k)]);
        f["blendshapes"] = b;
        f["visemes"] = v;
        list.push_back(f);
    }
    j["frames"] = list;
    return experiment::jsonText(j);
}

}  // namespace

bool isAvatarChannelsPath(const std::string& path) {
    const std::string ext = extensionOf(path);
    return ext == "csv" || ext == "json";
}

void writeAvatarChannels(const std::string& path, const std::vector<synth::AvatarFrame>& frames, double fps) {
    const std::string ext = extensionOf(path);
    if (!isAvatarChannelsPath(path))
        throw std::invalid_argument(path + ": the blend shapes are written as .csv (Live Link Face) or .json");
    if (frames.empty()) throw std::invalid_argument("no frames to write");
    io::writeFileAtomic(path, ext == "csv" ? liveLinkCsv(frames, fps) : channelsJson(frames, fps));
}

}  // namespace mp::cli
