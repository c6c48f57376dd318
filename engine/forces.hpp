// Forces (eqs. 1-3), divided through by the particle's virtual mass
// rho (s + C_M) A3 d^3. Each effect is a compile-time switch: a kernel built
// without an effect contains none of its arithmetic.
#pragma once
#include <cmath>
#include <type_traits>
#include <variant>

#include "core/physics.hpp"

namespace bedload {

// The acceleration in the linear form the exponential integrator needs:
//   a = -k u + F,  F = k U_fluid + a_other  (per component).
struct LinearForm {
    double k;       // drag relaxation rate k(|w|) [1/s], 0 without drag
    double fx, fy;  // forcing [m/s^2]
};

template <bool Drag, bool Gravity, bool Lift, bool Turbulence, bool Coupled = false>
struct Acceleration {
    const Physics& p;
    // With fluid_coupling, the column's view by value: its tables' addresses are then the
    // vector kernel's invariant bases (a gather from a base and 32-bit indices), not
    // pointers it loads from Physics on every pass.
    [[no_unique_address]] std::conditional_t<Coupled, ColumnFlow, std::monostate> column =
        column_of(p);

    static auto column_of(const Physics& physics) {
        if constexpr (Coupled)
            return physics.column;
        else
            return std::monostate{};
    }

    // The mean flow U(y): the clear-water log law, or with fluid_coupling the column the
    // grains slow down (core/fluid_column.hpp), looked up at the same cost.
    [[gnu::always_inline]] inline double mean_flow(double y) const {
        if constexpr (Coupled)
            return column.velocity(y);
        else
            return p.flow.velocity(y);
    }

    // The fluid velocity the particle sees: the mean flow plus, with turbulence, the
    // particle's own random-walk fluctuation (fu, fv); V = 0 otherwise.
    [[gnu::always_inline]] inline void fluid(double y, double fu, double fv, double& ux,
                                             double& uy) const {
        ux = mean_flow(y);
        uy = 0.0;
        if constexpr (Turbulence) {
            ux += fu;
            uy += fv;
        }
    }

    [[gnu::always_inline]] inline LinearForm linear(double y, double u, double v, double fu,
                                                    double fv) const {
        LinearForm out{0.0, 0.0, 0.0};
        if constexpr (Drag) {
            // C_D = C_D_inf + 24/Re gives k = 3 (C_D_inf |w| + 24 nu/d) / (4 (s+C_M) d): finite at
            // w = 0.
            double ux, uy;
            fluid(y, fu, fv, ux, uy);
            const double wx = ux - u, wy = uy - v;
            out.k = p.drag_quadratic * std::sqrt(wx * wx + wy * wy) + p.drag_linear;
            out.fx = out.k * ux;
            out.fy = out.k * uy;
        }
        if constexpr (Lift) {
            // Shear lift (Wiberg & Smith 1985): F_L = 1/2 rho C_L A2 d^2 (u_top^2 - u_bottom^2).
            const double top = mean_flow(y + 0.5 * p.d) - u;
            const double bottom = mean_flow(y - 0.5 * p.d) - u;
            out.fy += p.lift_factor * (top * top - bottom * bottom);
        }
        if constexpr (Gravity) out.fy -= p.reduced_gravity;  // gravity and buoyancy
        return out;
    }

    // a(y, u, v) for a particle at height y with velocity (u, v).
    [[gnu::always_inline]] inline void operator()(double y, double u, double v, double fu,
                                                  double fv, double& ax, double& ay) const {
        const LinearForm f = linear(y, u, v, fu, fv);
        if constexpr (Drag) {
            ax = f.fx - f.k * u;
            ay = f.fy - f.k * v;
        } else {  // k = 0: without this branch 0 * u stays in the kernel (NaN rules)
            ax = f.fx;
            ay = f.fy;
        }
    }
};

}  // namespace bedload
