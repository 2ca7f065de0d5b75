#include "aam/params_csv.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mp::aam {

namespace {

std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> out(1);
    for (char ch : line) {
        if (ch == ',') out.emplace_back();
        else if (ch != '\r') out.back() += ch;
    }
    return out;
}

}  // namespace

std::string formatParamsCsv(const Eigen::MatrixXf& params) {
    std::string out = "frame";
    for (Eigen::Index j = 0; j < params.cols(); ++j) out += ",p" + std::to_string(j);
    out += '\n';
    char buf[32];
    for (Eigen::Index t = 0; t < params.rows(); ++t) {
        out += std::to_string(t);
        for (Eigen::Index j = 0; j < params.cols(); ++j) {
            out += ',';
            if (std::isfinite(params(t, j))) {
                std::snprintf(buf, sizeof buf, "%.7g", params(t, j));
                out += buf;
            }
        }
        out += '\n';
    }
    return out;
}

Eigen::MatrixXf parseParamsCsv(const std::string& text, const std::string& what) {
    std::istringstream in(text);
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(what + ": empty file");
    const auto header = splitFields(line);
    if (header.size() < 2 || header[0] != "frame")
        throw std::runtime_error(what + ": header must be frame,p0,p1,... (got '" + line.substr(0, 40) + "')");
    for (size_t j = 1; j < header.size(); ++j)
        if (header[j] != "p" + std::to_string(j - 1))
            throw std::runtime_error(what + ": header column " + std::to_string(j) + " is '" + header[j] +
                                     "', expected p" + std::to_string(j - 1));
    const size_t cols = header.size() - 1;
    std::vector<std::vector<float>> rows;
    for (int lineNo = 2; std::getline(in, line); ++lineNo) {
        if (line.empty() || line == "\r") continue;
        const auto f = splitFields(line);
        const std::string where = what + " line " + std::to_string(lineNo);
        if (f.size() != cols + 1)
            throw std::runtime_error(where + ": " + std::to_string(f.size()) + " fields, expected " +
                                     std::to_string(cols + 1));
        if (f[0] != std::to_string(rows.size()))
            throw std::runtime_error(where + ": frame '" + f[0] + "', expected " + std::to_string(rows.size()));
        std::vector<float> row(cols);
        for (size_t j = 0; j < cols; ++j) {
            if (f[j + 1].empty()) {
                row[j] = std::numeric_limits<float>::quiet_NaN();
                continue;
            }
            char* end = nullptr;
            row[j] = std::strtof(f[j + 1].c_str(), &end);
            if (end == f[j + 1].c_str() || *end != '\0' || !std::isfinite(row[j]))
                throw std::runtime_error(where + ": '" + f[j + 1] + "' is not a number");
        }
        rows.push_back(std::move(row));
    }
    Eigen::MatrixXf m(rows.size(), cols);
    for (size_t t = 0; t < rows.size(); ++t)
        for (size_t j = 0; j < cols; ++j) m(t, j) = rows[t][j];
    return m;
}

}  // namespace mp::aam
