#include "train/ranked_sgplvm.hpp"

#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace mp::train {

namespace {

static_assert(std::is_trivially_copyable_v<gp::SgplvmConfig>, "the configuration travels as bytes");

constexpr char kMagic[8] = {'M', 'P', 'S', 'G', 'R', 'K', '0', '1'};

class Writer {
public:
    template <class T>
    void put(const T* p, size_t n) {
        const char* c = reinterpret_cast<const char*>(p);
        bytes.insert(bytes.end(), c, c + n * sizeof(T));
    }
    template <class M>
    void matrix(const M& m) {
        const int64_t shape[2] = {m.rows(), m.cols()};
        put(shape, 2);
        put(m.data(), size_t(m.size()));
    }
    std::vector<char> bytes;
};

class Reader {
public:
    explicit Reader(const std::vector<char>& b) : bytes_(b) {}
    template <class T>
    void get(T* p, size_t n) {
        if (n * sizeof(T) > bytes_.size() - at_) throw std::runtime_error("rank 0's SGPLVM inputs are truncated");
        std::memcpy(p, bytes_.data() + at_, n * sizeof(T));
        at_ += n * sizeof(T);
    }
    template <class M>
    M matrix() {
        int64_t shape[2];
        get(shape, 2);
        M m(shape[0], shape[1]);
        get(m.data(), size_t(m.size()));
        return m;
    }

private:
    const std::vector<char>& bytes_;
    size_t at_ = 0;
};

struct Inputs {
    std::vector<Eigen::MatrixXf> audio, visual;
    gp::SgplvmConfig config;
    gp::Mat X0;
};

std::vector<char> pack(const Inputs& in) {
    Writer w;
    w.put(kMagic, sizeof kMagic);
    w.put(&in.config, 1);
    const int64_t n = int64_t(in.audio.size());
    w.put(&n, 1);
    for (size_t i = 0; i < in.audio.size(); ++i) {
        w.matrix(in.audio[i]);
        w.matrix(in.visual[i]);
    }
    w.matrix(in.X0);
    return std::move(w.bytes);
}

Inputs unpack(const std::vector<char>& bytes) {
    Reader r(bytes);
    char magic[sizeof kMagic];
    r.get(magic, sizeof magic);
    if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw std::runtime_error("rank 0 sent something else");
    Inputs in;
    r.get(&in.config, 1);
    int64_t n = 0;
    r.get(&n, 1);
    for (int64_t i = 0; i < n; ++i) {
        in.audio.push_back(r.matrix<Eigen::MatrixXf>());
        in.visual.push_back(r.matrix<Eigen::MatrixXf>());
    }
    in.X0 = r.matrix<gp::Mat>();
    return in;
}

}  // namespace

TrainOptions::SgplvmFit fitOnRanks(const distributed::MpiWorld& world) {
    return [&world](const std::vector<Eigen::MatrixXf>& audio, const std::vector<Eigen::MatrixXf>& visual,
                    const gp::SgplvmConfig& config, const gp::Mat& X0, const gp::IterationCallback& callback) {
        std::vector<char> bytes = pack({audio, visual, config, X0});
        world.broadcast(bytes);
        return gp::trainSgplvm(audio, visual, config, X0, nullptr, callback, {}, world.dataParallel());
    };
}

void serveSgplvmRank(const distributed::MpiWorld& world) {
    std::vector<char> bytes;
    world.broadcast(bytes);
    const Inputs in = unpack(bytes);
    gp::trainSgplvm(in.audio, in.visual, in.config, in.X0, nullptr, {}, {}, world.dataParallel());
}

}  // namespace mp::train
