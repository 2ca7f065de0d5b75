#include "io/landmarks_csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/container.hpp"

namespace mp::io {

namespace {

// Shortest of %.6g / %.9g that reads back exactly (floats round-trip with 9).
std::string formatFloat(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    if (std::strtof(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

std::string header(Eigen::Index points) {
    std::string h = "frame";
    for (Eigen::Index i = 0; i < points; ++i) h += ",x" + std::to_string(i) + ",y" + std::to_string(i);
    return h;
}

std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> f;
    size_t start = 0;
    for (;;) {
        const size_t comma = line.find(',', start);
        f.push_back(line.substr(start, comma - start));
        if (comma == std::string::npos) return f;
        start = comma + 1;
    }
}

}  // namespace

std::string formatLandmarksCsv(const Eigen::MatrixXf& track) {
    if (track.cols() % 2) throw std::invalid_argument("landmark track needs an even column count (x, y pairs)");
    std::string out = header(track.cols() / 2) + "\n";
    for (Eigen::Index t = 0; t < track.rows(); ++t) {
        const bool present = track.row(t).allFinite();
        out += std::to_string(t);
        for (Eigen::Index j = 0; j < track.cols(); ++j) out += "," + (present ? formatFloat(track(t, j)) : "");
        out += "\n";
    }
    return out;
}

Eigen::MatrixXf parseLandmarksCsv(const std::string& text, const std::string& what) {
    std::istringstream in(text);
    std::string line;
    size_t lineNo = 1;
    auto fail = [&](const std::string& why) {
        throw FormatError(what + ", line " + std::to_string(lineNo) + ": " + why);
    };
    if (!std::getline(in, line)) fail("empty file (expected the header frame,x0,y0,...)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t columns = splitFields(line).size();
    if (columns < 3 || columns % 2 == 0 || line != header((columns - 1) / 2))
        fail("header must be frame,x0,y0,x1,y1,... (got '" + line.substr(0, 60) + "')");
    std::vector<float> values;
    Eigen::Index rows = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        const auto fields = splitFields(line);
        if (fields.size() != columns)
            fail(std::to_string(fields.size()) + " fields, expected " + std::to_string(columns));
        if (fields[0] != std::to_string(rows)) fail("frame number '" + fields[0] + "', expected " + std::to_string(rows));
        size_t empty = 0;
        for (size_t j = 1; j < columns; ++j) empty += fields[j].empty();
        if (empty != 0 && empty != columns - 1) fail("a frame must have all coordinates or none");
        for (size_t j = 1; j < columns; ++j) {
            if (empty) {
                values.push_back(std::numeric_limits<float>::quiet_NaN());
                continue;
            }
            char* end = nullptr;
            const float v = std::strtof(fields[j].c_str(), &end);
            if (end == fields[j].c_str() || *end || !std::isfinite(v))
                fail("'" + fields[j] + "' is not a finite number (column " + std::to_string(j) + ")");
            values.push_back(v);
        }
        ++rows;
    }
    const Eigen::Index cols = Eigen::Index(columns - 1);
    return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(values.data(), rows,
                                                                                                   cols);
}

void writeLandmarksCsv(const std::string& path, const Eigen::MatrixXf& track) {
    writeFileAtomic(path, formatLandmarksCsv(track));
}

Eigen::MatrixXf readLandmarksCsv(const std::string& path) {
    const auto bytes = readFile(path);
    return parseLandmarksCsv(std::string(bytes.begin(), bytes.end()), path);
}

}  // namespace mp::io
