#pragma once
// Synthetic data from a known HMM, shared by the evaluation tests.
#include <Eigen/Core>
#include <random>
#include <vector>

namespace mp::test {

// A state sequence of length n drawn from a Markov chain (row-stochastic
// transition, initial distribution).
inline std::vector<int> sampleStates(const Eigen::MatrixXd& transition, const Eigen::VectorXd& initial, int n,
                                     std::mt19937_64& rng) {
    auto draw = [&](const Eigen::VectorXd& p) {
        std::discrete_distribution<int> d(p.data(), p.data() + p.size());
        return d(rng);
    };
    std::vector<int> s(static_cast<size_t>(n));
    s[0] = draw(initial);
    for (int t = 1; t < n; ++t) s[size_t(t)] = draw(transition.row(s[size_t(t - 1)]).transpose());
    return s;
}

// Rows means.row(state_t) + sigma * standard normal noise.
inline Eigen::MatrixXd emit(const std::vector<int>& states, const Eigen::MatrixXd& means, double sigma,
                            std::mt19937_64& rng) {
    std::normal_distribution<double> noise(0, sigma);
    Eigen::MatrixXd x(Eigen::Index(states.size()), means.cols());
    for (size_t t = 0; t < states.size(); ++t)
        for (Eigen::Index d = 0; d < means.cols(); ++d) x(Eigen::Index(t), d) = means(states[t], d) + noise(rng);
    return x;
}

// For each of `estimated`'s rows, the index of the nearest row of `truth`.
inline std::vector<int> matchRows(const Eigen::MatrixXd& estimated, const Eigen::MatrixXd& truth) {
    std::vector<int> m;
    for (Eigen::Index i = 0; i < estimated.rows(); ++i) {
        Eigen::Index best;
        (truth.rowwise() - estimated.row(i)).rowwise().squaredNorm().minCoeff(&best);
        m.push_back(int(best));
    }
    return m;
}

}  // namespace mp::test
