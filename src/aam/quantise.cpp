#include "aam/quantise.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace mp::aam {

namespace {

template <class T>
void pack(const Eigen::MatrixXf& m, float maxInt, Quantised& q) {
    q.array.bytes.resize(size_t(m.size()) * sizeof(T));
    T* out = reinterpret_cast<T*>(q.array.bytes.data());
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
        const float peak = m.col(j).cwiseAbs().maxCoeff();
        q.scales[j] = peak > 0 ? peak / maxInt : 1.f;
        for (Eigen::Index i = 0; i < m.rows(); ++i)
            out[size_t(j) * m.rows() + i] = T(std::lround(m(i, j) / q.scales[j]));
    }
}

template <class T>
Eigen::MatrixXf unpack(const io::Array& a, const Eigen::VectorXf& scales) {
    const Eigen::Index cols = Eigen::Index(a.shape[0]), rows = Eigen::Index(a.shape[1]);
    Eigen::MatrixXf m(rows, cols);
    const T* in = reinterpret_cast<const T*>(a.bytes.data());
    for (Eigen::Index j = 0; j < cols; ++j)
        for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = float(in[size_t(j) * rows + i]) * scales[j];
    return m;
}

}  // namespace

Quantised quantiseColumns(const Eigen::MatrixXf& m, int bits) {
    Quantised q;
    q.scales.resize(m.cols());
    q.array.shape = {uint64_t(m.cols()), uint64_t(m.rows())};
    if (bits == 8) {
        q.array.dtype = io::DType::I8;
        pack<int8_t>(m, 127.f, q);
    } else if (bits == 16) {
        q.array.dtype = io::DType::I16;
        pack<int16_t>(m, 32767.f, q);
    } else {
        throw std::invalid_argument("quantiseColumns: bits must be 8 or 16, got " + std::to_string(bits));
    }
    return q;
}

Eigen::MatrixXf dequantiseColumns(const io::Array& a, const Eigen::VectorXf& scales, const std::string& what) {
    if (a.shape.size() != 2) throw io::FormatError(what + " must be a 2-D array");
    if (uint64_t(scales.size()) != a.shape[0])
        throw io::FormatError(what + " has " + std::to_string(a.shape[0]) + " columns but " +
                              std::to_string(scales.size()) + " scales");
    if (a.dtype == io::DType::I8) return unpack<int8_t>(a, scales);
    if (a.dtype == io::DType::I16) return unpack<int16_t>(a, scales);
    throw io::FormatError(what + " must be i8 or i16, it is " + io::dtypeName(a.dtype));
}

}  // namespace mp::aam
