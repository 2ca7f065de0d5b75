#include "gp/viterbi.hpp"

#include <stdexcept>

namespace mp::gp {

std::vector<int> viterbi(const Mat& logTrans, const Mat& logEmit, const Vec& logInit) {
    const Eigen::Index K = logTrans.rows(), T = logEmit.rows();
    if (K == 0 || logTrans.cols() != K || logEmit.cols() != K || logInit.size() != K)
        throw std::invalid_argument("viterbi: transition, emission and initial scores disagree on the state count");
    if (T == 0) return {};
    Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic> back(T, K);
    Vec score = logInit + logEmit.row(0).transpose(), next(K);
    for (Eigen::Index t = 1; t < T; ++t) {
        for (Eigen::Index j = 0; j < K; ++j) {
            Eigen::Index best;
            next[j] = (score + logTrans.col(j)).maxCoeff(&best) + logEmit(t, j);
            back(t, j) = static_cast<int>(best);
        }
        score.swap(next);
    }
    std::vector<int> path(T);
    Eigen::Index last;
    score.maxCoeff(&last);
    path[T - 1] = static_cast<int>(last);
    for (Eigen::Index t = T - 1; t > 0; --t) path[t - 1] = back(t, path[t]);
    return path;
}

}  // namespace mp::gp
