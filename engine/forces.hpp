// Forces (eqs. 1-3, spec 1.2), divided through by the particle's virtual mass
// rho (s + C_M) A3 d^3. Each effect is a compile-time switch: a kernel built
// without an effect contains none of its arithmetic.
#pragma once
#include <cmath>

#include "engine/physics.hpp"

namespace bedload {

struct ForceSet {
    bool drag, gravity, lift;
};

template <bool Drag, bool Gravity, bool Lift>
struct Acceleration {
    static constexpr ForceSet forces{Drag, Gravity, Lift};
    const Physics& p;

    // a(y, u, v) for a particle at height y with velocity (u, v); V = 0.
    inline void operator()(double y, double u, double v, double& ax, double& ay) const {
        ax = 0.0;
        ay = 0.0;
        if constexpr (Drag) {
            // Drag with C_D = C_D_inf + 24/Re: k = 3 (C_D_inf |w| + 24 nu/d) / (4 (s+C_M) d),
            // finite at |w| = 0.
            const double wx = p.flow.velocity(y) - u, wy = -v;
            const double w = std::sqrt(wx * wx + wy * wy);
            const double k = p.drag_quadratic * w + p.drag_linear;
            ax += k * wx;
            ay += k * wy;
        }
        if constexpr (Lift) {
            // Shear lift (Wiberg & Smith 1985): F_L = 1/2 rho C_L A2 d^2 (u_top^2 - u_bottom^2).
            const double top = p.flow.velocity(y + 0.5 * p.d) - u;
            const double bottom = p.flow.velocity(y - 0.5 * p.d) - u;
            ay += p.lift_factor * (top * top - bottom * bottom);
        }
        if constexpr (Gravity) {
            // Gravity and buoyancy: -(s - 1) g / (s + C_M).
            ay -= p.reduced_gravity;
        }
    }
};

}  // namespace bedload
