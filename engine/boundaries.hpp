// Boundaries: periodic x of length L, by minimum image.
#pragma once
#include <cmath>

namespace bedload {

struct PeriodicX {
    bool enabled = false;
    double length = 0.0;

    // The shift that brings particle j's image nearest to particle i.
    double image_shift(double xi, double xj) const {
        return enabled ? length * std::nearbyint((xi - xj) / length) : 0.0;
    }
    // Wraps x into [0, L); returns how many lengths were removed.
    long long wrap(double& x) const {
        if (!enabled) return 0;
        double n = std::floor(x / length);
        x -= n * length;
        if (x >= length) x -= length, n += 1.0;  // rounding at the upper edge
        if (x < 0.0) x = 0.0;
        return (long long)n;
    }
};

}  // namespace bedload
