#pragma once
// AAM parameter tracks as CSV, one row per video frame at the frame rate:
// header `frame,p0,p1,...`; a frame without parameters has empty fields (NaN in memory).
#include <Eigen/Core>
#include <string>

namespace mp::aam {

std::string formatParamsCsv(const Eigen::MatrixXf& params);  // [T, P]
// Throws std::runtime_error naming `what`, the line and the problem.
Eigen::MatrixXf parseParamsCsv(const std::string& text, const std::string& what = "parameters CSV");

}  // namespace mp::aam
