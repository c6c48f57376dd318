// Hand-written force-and-integration kernels, each for a build that never had the
// effects it leaves out: no template, no flag, the arithmetic written out. They
// repeat the templated kernel's operations in the same order, so both give the same
// result to a few ulp (tests/test_effects.cpp) and the benchmark compares only speed.
#pragma once
#include <cmath>

#include "core/physics.hpp"
#include "core/simd_math.hpp"
#include "engine/state.hpp"

namespace bedload::handwritten {

// Classical RK4 over every particle with an acceleration a(y, u, v), resting ones kept.
template <class Accel>
inline void advance_rk4(const Accel& accel, ParticleArrays& s, double dt) {
    const std::size_t n = s.size();
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict u = s.u.data();
    const double* __restrict v = s.v.data();
    double* __restrict xe = s.x_end.data();
    double* __restrict ye = s.y_end.data();
    double* __restrict ue = s.u_end.data();
    double* __restrict ve = s.v_end.data();
    // One vector loop of the engine's width, so the same vector log is called.
#pragma omp simd simdlen(kSimdLanes)
    for (std::size_t i = 0; i < n; ++i) {
        const double h2 = 0.5 * dt;
        double ax1, ay1, ax2, ay2, ax3, ay3, ax4, ay4;
        accel(y[i], u[i], v[i], ax1, ay1);
        const double u2 = u[i] + h2 * ax1, v2 = v[i] + h2 * ay1;
        accel(y[i] + h2 * v[i], u2, v2, ax2, ay2);
        const double u3 = u[i] + h2 * ax2, v3 = v[i] + h2 * ay2;
        accel(y[i] + h2 * v2, u3, v3, ax3, ay3);
        const double u4 = u[i] + dt * ax3, v4 = v[i] + dt * ay3;
        accel(y[i] + dt * v3, u4, v4, ax4, ay4);
        xe[i] = x[i] + dt / 6.0 * (u[i] + 2.0 * u2 + 2.0 * u3 + u4);
        ye[i] = y[i] + dt / 6.0 * (v[i] + 2.0 * v2 + 2.0 * v3 + v4);
        ue[i] = u[i] + dt / 6.0 * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4);
        ve[i] = v[i] + dt / 6.0 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4);
    }
    for (std::size_t i = 0; i < n; ++i)
        if (s.resting[i]) {
            xe[i] = x[i];
            ye[i] = y[i];
            ue[i] = 0.0;
            ve[i] = 0.0;
        }
}

// Drag in the log-law flow, gravity and buoyancy: a build without lift or turbulence.
struct DragGravity {
    const Physics& p;
    void operator()(double y, double u, double v, double& ax, double& ay) const {
        const double ux = p.flow.velocity(y);
        const double wx = ux - u, wy = 0.0 - v;
        const double k = p.drag_quadratic * std::sqrt(wx * wx + wy * wy) + p.drag_linear;
        ax = k * ux - k * u;
        ay = (k * 0.0 - p.reduced_gravity) - k * v;
    }
};

// Drag only: a build that never had gravity.
struct DragOnly {
    const Physics& p;
    void operator()(double y, double u, double v, double& ax, double& ay) const {
        const double ux = p.flow.velocity(y);
        const double wx = ux - u, wy = 0.0 - v;
        const double k = p.drag_quadratic * std::sqrt(wx * wx + wy * wy) + p.drag_linear;
        ax = k * ux - k * u;
        ay = k * 0.0 - k * v;
    }
};

// Gravity and buoyancy only: a build that never had drag (ballistic flight).
struct GravityOnly {
    const Physics& p;
    void operator()(double, double, double, double& ax, double& ay) const {
        ax = 0.0;
        ay = -p.reduced_gravity;
    }
};

}  // namespace bedload::handwritten
