#include "eval/baselines.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "stats/hmm.hpp"

namespace mp::eval {
namespace {

std::vector<Eigen::MatrixXd> windows(const std::vector<Eigen::MatrixXd>& audio, int before, int after) {
    std::vector<Eigen::MatrixXd> out;
    for (const auto& a : audio) out.push_back(contextWindows(a, before, after));
    return out;
}

void requireContext(const std::string& method, int before, int after) {
    if (before < 0 || after < 0) throw std::invalid_argument(method + ": context must be >= 0 frames");
}

std::string label(const char* key, double value) {
    std::ostringstream s;
    s << key << "=" << value;
    return s.str();
}

}  // namespace

void MeanFace::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireTrainingPairs(name(), audio, visual);
    const Eigen::MatrixXd all = stats::stackRows(visual);
    if (all.rows() == 0) throw std::invalid_argument("mean-face train: no frames");
    mean_ = all.colwise().mean();
    audioWidth_ = audio[0].cols();
}

Eigen::MatrixXd MeanFace::predict(const Eigen::MatrixXd& audio) const {
    requirePredictInput(name(), mean_.size() > 0, audioWidth_, audio);
    return mean_.replicate(audio.rows(), 1);
}

void LinearMap::fit(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double lambda) {
    if (x.rows() != y.rows() || x.rows() == 0) throw std::invalid_argument("LinearMap: need as many (>0) inputs as outputs");
    if (!(lambda >= 0)) throw std::invalid_argument("LinearMap: lambda must be >= 0");
    const double n = double(x.rows());
    const Eigen::RowVectorXd xMean = x.colwise().mean(), yMean = y.colwise().mean();
    const Eigen::MatrixXd xc = x.rowwise() - xMean;
    Eigen::MatrixXd gram = xc.transpose() * xc / n;
    // A tiny floor keeps the unregularised fit solvable for collinear inputs.
    gram.diagonal().array() += lambda + 1e-12 * std::max(1.0, gram.diagonal().maxCoeff());
    const Eigen::LLT<Eigen::MatrixXd> llt(gram);
    if (llt.info() != Eigen::Success) throw std::runtime_error("LinearMap: normal equations not positive definite");
    w_ = llt.solve(xc.transpose() * (y.rowwise() - yMean) / n);
    b_ = yMean - xMean * w_;
}

Eigen::MatrixXd LinearMap::apply(const Eigen::MatrixXd& x) const {
    if (x.cols() != w_.rows()) throw std::invalid_argument("LinearMap: wrong input width");
    return (x * w_).rowwise() + b_;
}

EnergyRegression::EnergyRegression(Options options) : options_(options) {
    if (options_.smoothingFrames < 0) throw std::invalid_argument("energy-regression: smoothing must be >= 0");
}

Eigen::MatrixXd EnergyRegression::energyFeatures(const Eigen::MatrixXd& audio) const {
    if (options_.energyColumn >= audio.cols())
        throw std::invalid_argument("energy-regression: audio has no column " + std::to_string(options_.energyColumn));
    const Eigen::VectorXd e =
        options_.energyColumn < 0 ? Eigen::VectorXd(audio.rowwise().mean()) : Eigen::VectorXd(audio.col(options_.energyColumn));
    if (options_.smoothingFrames == 0) return e;
    const int s = options_.smoothingFrames;
    const Eigen::MatrixXd window = contextWindows(e, s, s);
    Eigen::MatrixXd f(e.size(), 2);
    f.col(0) = e;
    f.col(1) = window.rowwise().mean();
    return f;
}

void EnergyRegression::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireTrainingPairs(name(), audio, visual);
    std::vector<Eigen::MatrixXd> features;
    for (const auto& a : audio) features.push_back(energyFeatures(a));
    map_.fit(stats::stackRows(features), stats::stackRows(visual), 0);
    audioWidth_ = audio[0].cols();
}

Eigen::MatrixXd EnergyRegression::predict(const Eigen::MatrixXd& audio) const {
    requirePredictInput(name(), audioWidth_ > 0, audioWidth_, audio);
    return map_.apply(energyFeatures(audio));
}

RidgeRegression::RidgeRegression(Options options) : options_(options) {
    requireContext(name(), options_.before, options_.after);
    if (!(options_.lambda >= 0)) throw std::invalid_argument("ridge-regression: lambda must be >= 0");
}

void RidgeRegression::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireTrainingPairs(name(), audio, visual);
    standardiser_ = Standardiser(audio);
    std::vector<Eigen::MatrixXd> scaled;
    for (const auto& a : audio) scaled.push_back(standardiser_.apply(a));
    map_.fit(stats::stackRows(windows(scaled, options_.before, options_.after)), stats::stackRows(visual),
             options_.lambda);
    trained_ = true;
}

Eigen::MatrixXd RidgeRegression::predict(const Eigen::MatrixXd& audio) const {
    requirePredictInput(name(), trained_, standardiser_.mean().size(), audio);
    return map_.apply(contextWindows(standardiser_.apply(audio), options_.before, options_.after));
}

NearestNeighbour::NearestNeighbour(Options options) : options_(options) {
    requireContext(name(), options_.before, options_.after);
    if (options_.k < 1) throw std::invalid_argument("nearest-neighbour: k must be >= 1");
}

void NearestNeighbour::train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) {
    requireTrainingPairs(name(), audio, visual);
    standardiser_ = Standardiser(audio);
    std::vector<Eigen::MatrixXd> scaled;
    for (const auto& a : audio) scaled.push_back(standardiser_.apply(a));
    keys_ = stats::stackRows(windows(scaled, options_.before, options_.after));
    values_ = stats::stackRows(visual);
    if (keys_.rows() < options_.k)
        throw std::invalid_argument("nearest-neighbour train: fewer training frames than k");
    keyNorms_ = keys_.rowwise().squaredNorm();
    trained_ = true;
}

Eigen::MatrixXd NearestNeighbour::predict(const Eigen::MatrixXd& audio) const {
    requirePredictInput(name(), trained_, standardiser_.mean().size(), audio);
    const Eigen::MatrixXd query = contextWindows(standardiser_.apply(audio), options_.before, options_.after);
    // Squared distances up to the query's own norm, which does not change the ranking.
    const Eigen::MatrixXd score = (-2 * query * keys_.transpose()).rowwise() + keyNorms_.transpose();
    Eigen::MatrixXd out(query.rows(), values_.cols());
    std::vector<Eigen::Index> idx(size_t(keys_.rows()));
    for (Eigen::Index t = 0; t < query.rows(); ++t) {
        std::iota(idx.begin(), idx.end(), 0);
        std::partial_sort(idx.begin(), idx.begin() + options_.k, idx.end(),
                          [&](Eigen::Index a, Eigen::Index b) { return score(t, a) < score(t, b); });
        Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(values_.cols());
        for (int j = 0; j < options_.k; ++j) sum += values_.row(idx[size_t(j)]);
        out.row(t) = sum / options_.k;
    }
    return out;
}

std::unique_ptr<ValidatedModel> makeValidatedRidge(const std::vector<double>& lambdas, RidgeRegression::Options options,
                                                   double validationFraction, uint64_t seed) {
    std::vector<Candidate> candidates;
    for (double l : lambdas) {
        options.lambda = l;
        candidates.push_back({label("lambda", l), [options] { return std::make_unique<RidgeRegression>(options); }});
    }
    return std::make_unique<ValidatedModel>("ridge-regression", std::move(candidates), validationFraction, seed);
}

std::unique_ptr<ValidatedModel> makeValidatedNearestNeighbour(const std::vector<int>& ks,
                                                              NearestNeighbour::Options options,
                                                              double validationFraction, uint64_t seed) {
    std::vector<Candidate> candidates;
    for (int k : ks) {
        options.k = k;
        candidates.push_back({label("k", k), [options] { return std::make_unique<NearestNeighbour>(options); }});
    }
    return std::make_unique<ValidatedModel>("nearest-neighbour", std::move(candidates), validationFraction, seed);
}

}  // namespace mp::eval
