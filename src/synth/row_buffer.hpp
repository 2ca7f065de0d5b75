#pragma once
// Rows of a stream indexed by their global frame number: append at the end,
// drop from the front. Storage grows by doubling and is compacted in place,
// so a stream whose window stays bounded stops allocating after warm-up.
#include "gp/types.hpp"

namespace mp::synth {

class RowBuffer {
public:
    explicit RowBuffer(int cols = 0) : data_(16, cols) {}

    int first() const { return first_; }        // global index of the oldest kept row
    int end() const { return first_ + count_; } // one past the newest
    int cols() const { return static_cast<int>(data_.cols()); }

    auto row(int global) { return data_.row(offset_ + global - first_); }
    auto row(int global) const { return data_.row(offset_ + global - first_); }
    // Rows [from, from + n) as a block (contiguous in storage).
    auto rows(int from, int n) const { return data_.middleRows(offset_ + from - first_, n); }

    template <class Row>
    void append(const Row& r) {
        if (offset_ + count_ == data_.rows()) makeRoom();
        data_.row(offset_ + count_++) = r;
    }

    void dropBefore(int global) {
        const int n = std::min(global - first_, count_);
        if (n <= 0) return;
        first_ += n;
        offset_ += n;
        count_ -= n;
    }

private:
    void makeRoom() {
        if (offset_ > 0 && count_ <= data_.rows() / 2) {
            // Compact: move the kept rows to the top (no allocation).
            for (int i = 0; i < count_; ++i) data_.row(i) = data_.row(offset_ + i);
        } else {
            gp::Mat grown(2 * data_.rows(), data_.cols());
            grown.topRows(count_) = data_.middleRows(offset_, count_);
            data_.swap(grown);
        }
        offset_ = 0;
    }

    gp::Mat data_;
    int first_ = 0, offset_ = 0, count_ = 0;
};

}  // namespace mp::synth
