#pragma once
// Linear quantisation of a basis matrix to 8 or 16 bits, one scale per column,
// stored transposed (column-major rows: one contiguous run per basis vector).
#include <Eigen/Core>
#include <string>

#include "io/container.hpp"

namespace mp::aam {

struct Quantised {
    io::Array array;         // I8 or I16, shape [cols, rows]
    Eigen::VectorXf scales;  // value = integer * scale
};

// Throws std::invalid_argument unless bits is 8 or 16.
Quantised quantiseColumns(const Eigen::MatrixXf& m, int bits);
// The matrix back (rows x cols); throws io::FormatError naming `what` on a bad array.
Eigen::MatrixXf dequantiseColumns(const io::Array& a, const Eigen::VectorXf& scales, const std::string& what);

}  // namespace mp::aam
