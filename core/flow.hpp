// Flow: clear-water mean flow, V = 0, rough-wall log law.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/simd_math.hpp"

namespace bedload {

struct LogLawFlow {
    double u_star = 0;     // friction velocity u*
    double kappa = 0.4;    // von Karman constant
    double origin = 0;     // y0: the log law's origin (assumption: -0.25 d)
    double roughness = 1;  // ks (assumption: d)

    // U(y) = (u*/kappa) ln(30 (y - y0) / ks) where 30 (y - y0) > ks, else 0. Written
    // without a branch (ln 1 = 0), so that vector loops call the vector log.
    [[gnu::always_inline]] double velocity(double y) const {
        const double arg = 30.0 * (y - origin) / roughness;
        return (u_star / kappa) * std::log(std::max(arg, 1.0));
    }
};

}  // namespace bedload
