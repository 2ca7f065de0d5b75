#pragma once
// Landmark tracks as CSV: the exchange format between face tracking, AAM
// fitting and synthesis. Header `frame,x0,y0,x1,y1,...`, one row per video
// frame in order (frame = 0, 1, ...), pixel coordinates of the video frame.
// A frame without landmarks has empty fields (never zeros); in memory that
// row is NaN.
#include <Eigen/Core>
#include <string>

namespace mp::io {

// track: [T, 2 * points], NaN rows for frames without landmarks.
std::string formatLandmarksCsv(const Eigen::MatrixXf& track);
// Throws FormatError naming `what`, the line and the problem.
Eigen::MatrixXf parseLandmarksCsv(const std::string& text, const std::string& what = "landmarks CSV");

void writeLandmarksCsv(const std::string& path, const Eigen::MatrixXf& track);  // atomic
Eigen::MatrixXf readLandmarksCsv(const std::string& path);

}  // namespace mp::io
