#pragma once
// A fixed-capacity window onto an unbounded sample stream, addressed by
// absolute sample index: the streaming stages append input, read the samples
// their current output needs, and discard what no later output reaches.
// Capacity is allocated once; nothing here allocates afterwards.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace mp::audio {

class SlidingBuffer {
public:
    SlidingBuffer() = default;
    SlidingBuffer(size_t capacity, int64_t firstIndex) : data_(capacity), begin_(firstIndex) {}

    int64_t begin() const { return begin_; }
    int64_t end() const { return begin_ + static_cast<int64_t>(size_); }
    size_t space() const { return data_.size() - size_; }

    // Appends min(n, space()) samples (zeros if `in` is null); returns how many.
    size_t append(const float* in, size_t n) {
        const size_t take = std::min(n, space());
        if (in)
            std::memcpy(data_.data() + size_, in, take * sizeof(float));
        else
            std::fill_n(data_.data() + size_, take, 0.0f);
        size_ += take;
        return take;
    }

    // Samples [index, index + n) must lie inside [begin(), end()).
    const float* at(int64_t index) const { return data_.data() + (index - begin_); }

    void discardBefore(int64_t index) {
        const size_t drop = static_cast<size_t>(std::clamp<int64_t>(index - begin_, 0, static_cast<int64_t>(size_)));
        if (drop == 0) return;
        std::memmove(data_.data(), data_.data() + drop, (size_ - drop) * sizeof(float));
        size_ -= drop;
        begin_ += static_cast<int64_t>(drop);
    }

private:
    std::vector<float> data_;
    size_t size_ = 0;
    int64_t begin_ = 0;
};

}  // namespace mp::audio
