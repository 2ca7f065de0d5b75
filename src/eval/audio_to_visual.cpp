#include "eval/audio_to_visual.hpp"

#include <stdexcept>

namespace mp::eval {

void requireTrainingPairs(const std::string& method, const std::vector<Eigen::MatrixXd>& audio,
                          const std::vector<Eigen::MatrixXd>& visual) {
    const std::string where = method + " train: ";
    if (audio.empty()) throw std::invalid_argument(where + "no training sequences");
    if (audio.size() != visual.size())
        throw std::invalid_argument(where + std::to_string(audio.size()) + " audio but " +
                                    std::to_string(visual.size()) + " visual sequences");
    for (size_t i = 0; i < audio.size(); ++i) {
        if (audio[i].rows() != visual[i].rows())
            throw std::invalid_argument(where + "sequence " + std::to_string(i) + " has " +
                                        std::to_string(audio[i].rows()) + " audio but " +
                                        std::to_string(visual[i].rows()) + " visual frames");
        if (audio[i].cols() != audio[0].cols() || visual[i].cols() != visual[0].cols())
            throw std::invalid_argument(where + "sequence " + std::to_string(i) + " differs in feature width");
        if (!audio[i].allFinite() || !visual[i].allFinite())
            throw std::invalid_argument(where + "sequence " + std::to_string(i) + " contains NaN or infinity");
    }
}

void requirePredictInput(const std::string& method, bool trained, Eigen::Index expectedColumns,
                         const Eigen::MatrixXd& audio) {
    if (!trained) throw std::logic_error(method + " predict: called before train");
    if (audio.cols() != expectedColumns)
        throw std::invalid_argument(method + " predict: audio has " + std::to_string(audio.cols()) +
                                    " features per frame, trained on " + std::to_string(expectedColumns));
    if (audio.rows() == 0) throw std::invalid_argument(method + " predict: no frames");
    if (!audio.allFinite()) throw std::invalid_argument(method + " predict: audio contains NaN or infinity");
}

}  // namespace mp::eval
