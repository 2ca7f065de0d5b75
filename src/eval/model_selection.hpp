#pragma once
// Choosing a method's setting (number of HMM states, ridge penalty, k) on
// validation sequences split off the training data, never on test data.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "eval/audio_to_visual.hpp"

namespace mp::eval {

struct Candidate {
    std::string label;  // e.g. "states=16"
    std::function<std::unique_ptr<AudioToVisual>()> make;
};

struct ValidationSplit {
    std::vector<size_t> fit, validation;  // sequence indices, disjoint, both non-empty
};

// A seeded random split of n >= 2 sequences: round(fraction * n) of them
// (at least 1, at most n - 1) for validation.
ValidationSplit splitForValidation(size_t n, double fraction, uint64_t seed);

struct ValidationResult {
    size_t best = 0;             // index of the candidate with the lowest error
    std::vector<double> errors;  // visual RMS error (metrics.hpp rmsError, pooled) per candidate
};

// Trains every candidate on the fitting part of the split and scores it on
// the validation part.
ValidationResult validateCandidates(const std::vector<Candidate>& candidates,
                                    const std::vector<Eigen::MatrixXd>& audio,
                                    const std::vector<Eigen::MatrixXd>& visual, const ValidationSplit& split);

// A method whose setting is chosen on validation: train() validates the
// candidates, then retrains the best one on all the training sequences.
class ValidatedModel : public AudioToVisual {
public:
    ValidatedModel(std::string name, std::vector<Candidate> candidates, double validationFraction = 0.2,
                   uint64_t seed = 1);
    void train(const std::vector<Eigen::MatrixXd>& audio, const std::vector<Eigen::MatrixXd>& visual) override;
    Eigen::MatrixXd predict(const Eigen::MatrixXd& audio) const override;
    std::string name() const override { return name_; }

    // After train(): the chosen candidate's label and every candidate's error.
    const std::string& chosenLabel() const;
    const ValidationResult& validation() const { return result_; }

private:
    std::string name_;
    std::vector<Candidate> candidates_;
    double fraction_;
    uint64_t seed_;
    ValidationResult result_;
    std::unique_ptr<AudioToVisual> chosen_;
};

}  // namespace mp::eval
