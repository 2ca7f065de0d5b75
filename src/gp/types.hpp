#pragma once
// Matrix types shared by the GP code: double precision for training and the
// per-frame maths (f64 is native in WASM); models are stored as float32.
#include <Eigen/Core>

namespace mp::gp {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
// One point as a row, possibly a row of a column-major matrix (strided).
using RowRef = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
using ConstRowRef = Eigen::Ref<const Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;

}  // namespace mp::gp
