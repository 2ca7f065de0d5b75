#include "host/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "common/duration.hpp"

namespace mp {

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()),
      lastDraw_(start_ - std::chrono::seconds(10)), tty_(::isatty(2)) {}

Progress::~Progress() { finish(); }

void Progress::setTotal(size_t total) {
    std::lock_guard<std::mutex> lock(mu_);
    total_ = total;
}

void Progress::advance(size_t n) {
    std::lock_guard<std::mutex> lock(mu_);
    const bool reached = done_ < total_ && done_ + n >= total_;
    done_ += n;
    // The total can be an estimate (a video header's frame count): past it, it
    // grows with the work instead of reading "25/20 (125%)".
    total_ = std::max(total_, done_);
    draw(reached);
}

void Progress::note(const std::string& message) {
    std::lock_guard<std::mutex> lock(mu_);
    std::fprintf(stderr, "%s%s\n", tty_ ? "\r\033[K" : "", message.c_str());
    draw(true);
}

void Progress::finish() {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_) return;
    finished_ = true;
    draw(true);
    if (tty_) std::fputc('\n', stderr);
}

void Progress::draw(bool force) {
    const auto now = std::chrono::steady_clock::now();
    // Not a terminal (CI logs): one line every 5 s instead of redrawing.
    const auto every = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
    if (!force && now - lastDraw_ < every) return;
    lastDraw_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? done_ / elapsed : 0;
    const double eta = rate > 0 && total_ > done_ ? (total_ - done_) / rate : 0;
    std::fprintf(stderr, "%s%s: %zu/%zu (%.0f%%) %.1f/s elapsed %s eta %s%s", tty_ ? "\r\033[K" : "",
                 label_.c_str(), done_, total_, total_ ? 100.0 * done_ / total_ : 100.0, rate,
                 formatDuration(elapsed).c_str(), formatDuration(eta).c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
}

}  // namespace mp
