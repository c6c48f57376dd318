#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>

#include "app/commands.hpp"

namespace bedload::app {

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), enabled_(isatty(2) != 0) {}

ProgressBar::~ProgressBar() {
    if (enabled_ && last_ >= 0) fmt::print(stderr, "\r\033[K");
}

void ProgressBar::update(double fraction) {
    if (!enabled_) return;
    const int percent = int(std::clamp(fraction, 0.0, 1.0) * 100.0);
    if (percent == last_) return;
    last_ = percent;
    const int width = 30, filled = percent * width / 100;
    fmt::print(stderr, "\r{} [{}{}] {:3d}%", label_, std::string(std::size_t(filled), '#'),
               std::string(std::size_t(width - filled), '.'), percent);
    std::fflush(stderr);
}

}  // namespace bedload::app
