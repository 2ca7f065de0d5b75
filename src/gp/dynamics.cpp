#include "gp/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mp::gp {

Transitions makeTransitions(const std::vector<SequenceSpan>& spans, int numFrames) {
    if (spans.empty()) throw std::invalid_argument("dynamics: no sequences given");
    std::vector<SequenceSpan> sorted = spans;
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.start < b.start; });
    Transitions tr;
    int end = 0;
    for (const SequenceSpan& s : sorted) {
        if (s.length <= 0) throw std::invalid_argument("dynamics: a sequence has length " + std::to_string(s.length));
        if (s.start < end) throw std::invalid_argument("dynamics: sequences overlap at frame " + std::to_string(s.start));
        if (s.start + s.length > numFrames)
            throw std::invalid_argument("dynamics: a sequence ends at frame " + std::to_string(s.start + s.length) +
                                        " beyond the " + std::to_string(numFrames) + " frames");
        tr.firsts.push_back(s.start);
        for (int t = s.start + 1; t < s.start + s.length; ++t) {
            tr.from.push_back(t - 1);
            tr.to.push_back(t);
        }
        end = s.start + s.length;
    }
    return tr;
}

Mat gatherRows(const Mat& X, const std::vector<int>& rows) {
    Mat out(rows.size(), X.cols());
    for (size_t i = 0; i < rows.size(); ++i) out.row(i) = X.row(rows[i]);
    return out;
}

void scatterAddRows(const Mat& G, const std::vector<int>& rows, Mat& dX) {
    for (size_t i = 0; i < rows.size(); ++i) dX.row(rows[i]) += G.row(i);
}

double dynamicsLogPrior(const Kernel& kernel, double logBeta, const Mat& X, const Transitions& tr, Approx approx,
                        const Mat& Xu, Mat* dX, GpGradient* grad, const SumAcrossRanks* sum) {
    constexpr double kLog2Pi = 1.8378770664093454836;
    const Mat first = gatherRows(X, tr.firsts);
    double L = -0.5 * first.squaredNorm() - 0.5 * static_cast<double>(first.size()) * kLog2Pi;
    if (sum) (*sum)(&L, 1);
    if (dX) scatterAddRows(-first, tr.firsts, *dX);
    if (tr.from.empty()) {
        if (sum) throw std::invalid_argument("dynamics: a rank's shard has no transitions");  // only single-frame sequences: no transitions to model
        if (grad) *grad = GpGradient{Mat(), Mat::Zero(Xu.rows(), Xu.cols()), Vec::Zero(kernel.numParams()), 0.0, Mat()};
        return L;
    }
    const Mat Xin = gatherRows(X, tr.from), Xout = gatherRows(X, tr.to);
    GpGradient g;
    const bool needGrad = dX || grad;
    L += gpLogLikelihood(kernel, logBeta, Xin, Xout, approx, Xu, needGrad ? &g : nullptr, dX != nullptr, sum);
    if (dX) {
        scatterAddRows(g.dX, tr.from, *dX);
        scatterAddRows(g.dY, tr.to, *dX);
    }
    if (grad) *grad = std::move(g);
    return L;
}

}  // namespace mp::gp
