// Wall time of the engine's stages (StageTimes, the contact scheduler's timers).
#pragma once
#include <chrono>

namespace bedload {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace bedload
