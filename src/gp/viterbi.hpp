#pragma once
// Most probable state path of an HMM, in log space.
#include <vector>

#include "gp/types.hpp"

namespace mp::gp {

// logTrans (K x K): log score of moving from state i to state j; logEmit
// (T x K): log score of frame t in state j; logInit (K): first-frame prior.
// Ties go to the lowest state index. Throws std::invalid_argument on bad shapes.
std::vector<int> viterbi(const Mat& logTrans, const Mat& logEmit, const Vec& logInit);

}  // namespace mp::gp
