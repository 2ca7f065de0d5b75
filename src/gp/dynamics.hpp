#pragma once
// GPDM dynamics prior on the latent points (Wang, Fleet & Hertzmann): within
// each training sequence x_t = h(x_{t-1}) + noise with a GP prior on h, so
//   log P(X) = log p(X_out | X_in) + sum over sequences log N(x_first | 0, I),
// X_in = [x_1 .. x_{T-1}], X_out = [x_2 .. x_T]. Transitions never cross from
// one sequence into the next. The GP term uses the same exact/DTC/FITC code
// as the observation GPs, so with inducing points it is O(N M^2).
#include <vector>

#include "gp/gp_likelihood.hpp"

namespace mp::gp {

struct SequenceSpan {
    int start = 0;
    int length = 0;
};

// Row indices of consecutive frames (from -> to) and of each sequence's first frame.
struct Transitions {
    std::vector<int> from, to, firsts;
};
// Throws std::invalid_argument for empty, overlapping or out-of-range spans.
Transitions makeTransitions(const std::vector<SequenceSpan>& spans, int numFrames);

Mat gatherRows(const Mat& X, const std::vector<int>& rows);
void scatterAddRows(const Mat& G, const std::vector<int>& rows, Mat& dX);

// Log prior of X; adds dlogP/dX to *dX (N x q, may be null) and fills *grad with
// the gradient wrt the dynamics kernel, log beta and inducing points (may be null).
// With `sum`, X holds this rank's sequences (each rank must have a transition)
// and the prior is all ranks' (gp/data_parallel.hpp).
double dynamicsLogPrior(const Kernel& kernel, double logBeta, const Mat& X, const Transitions& tr, Approx approx,
                        const Mat& Xu, Mat* dX, GpGradient* grad, const SumAcrossRanks* sum = nullptr);

}  // namespace mp::gp
