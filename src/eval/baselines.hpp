#pragma once
// Simple audio-to-visual baselines on the same features as the real methods.
#include <vector>

#include "eval/audio_to_visual.hpp"
#include "eval/features.hpp"
#include "eval/model_selection.hpp"

namespace mp::eval {

// Predicts the mean training visual vector at every frame: the error of a
// face that does not move.
class MeanFace : public AudioToVisual {
public:
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return "mean-face"; }

private:
    Eigen::RowVectorXd mean_;
    Eigen::Index audioWidth_ = 0;
};

// An affine map fitted by ridge regression with an unpenalised intercept:
// minimises (1/N) sum_t ||y_t - W' x_t - b||^2 + lambda ||W||^2 (Frobenius).
class LinearMap {
public:
    void fit(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double lambda);
    Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
    const Eigen::MatrixXd& weights() const { return w_; }       // [D_in, D_out]
    const Eigen::RowVectorXd& intercept() const { return b_; }  // [D_out]

private:
    Eigen::MatrixXd w_;
    Eigen::RowVectorXd b_;
};

// What simple lip-sync tools do: loudness drives the mouth. The frame's
// loudness and its moving average over +-smoothingFrames frames are mapped
// linearly onto the visual parameters. Loudness is one column (an MFCC's c0,
// a log energy) or, by default, the mean of every column: for log-mel
// filterbanks, the log of the band energies' geometric mean.
class EnergyRegression : public AudioToVisual {
public:
    struct Options {
        int energyColumn = -1;  // < 0: the mean of every column
        int smoothingFrames = 2;  // 0: the energy alone
    };
    EnergyRegression() : EnergyRegression(Options{}) {}
    explicit EnergyRegression(Options options);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return "energy-regression"; }

private:
    Eigen::MatrixXd energyFeatures(const Eigen::MatrixXd& audio) const;
    Options options_;
    LinearMap map_;
    Eigen::Index audioWidth_ = 0;
};

// Ridge regression from a context window of standardised audio frames
// (t - before .. t + after) to the visual parameters of frame t.
class RidgeRegression : public AudioToVisual {
public:
    struct Options {
        int before = 3, after = 3;
        double lambda = 1e-2;  // per-frame scale, see LinearMap
    };
    RidgeRegression() : RidgeRegression(Options{}) {}
    explicit RidgeRegression(Options options);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return "ridge-regression"; }
    const LinearMap& map() const { return map_; }

private:
    Options options_;
    Standardiser standardiser_;
    LinearMap map_;
    bool trained_ = false;
};

// Frame lookup: the visual parameters averaged over the k training frames
// whose standardised audio context windows are nearest (Euclidean).
class NearestNeighbour : public AudioToVisual {
public:
    struct Options {
        int before = 3, after = 3;
        int k = 5;
    };
    NearestNeighbour() : NearestNeighbour(Options{}) {}
    explicit NearestNeighbour(Options options);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return "nearest-neighbour"; }

private:
    Options options_;
    Standardiser standardiser_;
    Eigen::MatrixXd keys_, values_;  // training windows [N, D], visual [N, V]
    Eigen::VectorXd keyNorms_;       // squared norms of keys_ rows
    bool trained_ = false;
};

// Ridge regression with lambda chosen on validation sequences.
std::unique_ptr<ValidatedModel> makeValidatedRidge(const std::vector<double>& lambdas = {1e-4, 1e-3, 1e-2, 1e-1, 1},
                                                   RidgeRegression::Options options = {},
                                                   double validationFraction = 0.2, uint64_t seed = 1);

// Nearest-neighbour lookup with k chosen on validation sequences.
std::unique_ptr<ValidatedModel> makeValidatedNearestNeighbour(const std::vector<int>& ks = {1, 3, 5, 10},
                                                              NearestNeighbour::Options options = {},
                                                              double validationFraction = 0.2, uint64_t seed = 1);

}  // namespace mp::eval
