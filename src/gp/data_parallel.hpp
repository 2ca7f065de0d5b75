#pragma once
// Data-parallel evaluation of the sparse GP objectives. Given the inducing
// points, a DTC/FITC log likelihood and its gradient need the frames only
// through a few M x M and M x D sums over frames (the decomposition Gal, van
// der Wilk and Rasmussen (2014) distribute): each rank holds a shard of the
// sequences, the sums are reduced across ranks at three points of an
// evaluation, and every rank gets the whole objective and gradient, so all run
// the same optimiser in lockstep. The reduction is the host's (MPI in the
// native tool, src/distributed); the GP code only calls it.
#include <cstddef>
#include <functional>

namespace mp::gp {

// Replaces values[0, n) by their sums over all ranks, the same on every rank;
// every rank calls it at the same points with the same n.
using SumAcrossRanks = std::function<void(double* values, size_t n)>;

struct DataParallel {
    int rank = 0, ranks = 1;
    SumAcrossRanks sum;  // empty: one process holds all the data
};

}  // namespace mp::gp
