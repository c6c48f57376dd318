// Integrators: one step of the equations of motion without contacts. The
// contact stages then work on the chord from the step's start to its end.
#pragma once
#include "engine/scene.hpp"
#include "engine/state.hpp"

namespace bedload {

struct Physics;

// One step of (x, y, u, v)' = (u, v, a(y, u, v)).
template <IntegratorKind Kind, class Accel>
inline void integrate_one(const Accel& accel, double dt, double& x, double& y, double& u,
                          double& v) {
    if constexpr (Kind == IntegratorKind::euler) {
        double ax, ay;
        accel(y, u, v, ax, ay);
        x += dt * u;
        y += dt * v;
        u += dt * ax;
        v += dt * ay;
    } else if constexpr (Kind == IntegratorKind::heun) {
        double ax1, ay1, ax2, ay2;
        accel(y, u, v, ax1, ay1);
        const double u2 = u + dt * ax1, v2 = v + dt * ay1, y2 = y + dt * v;
        accel(y2, u2, v2, ax2, ay2);
        x += 0.5 * dt * (u + u2);
        y += 0.5 * dt * (v + v2);
        u += 0.5 * dt * (ax1 + ax2);
        v += 0.5 * dt * (ay1 + ay2);
    } else {
        // Classical RK4, the paper's "Runge-Kutta" (assumed).
        const double h2 = 0.5 * dt;
        double ax1, ay1, ax2, ay2, ax3, ay3, ax4, ay4;
        accel(y, u, v, ax1, ay1);
        const double u2 = u + h2 * ax1, v2 = v + h2 * ay1;
        accel(y + h2 * v, u2, v2, ax2, ay2);
        const double u3 = u + h2 * ax2, v3 = v + h2 * ay2;
        accel(y + h2 * v2, u3, v3, ax3, ay3);
        const double u4 = u + dt * ax3, v4 = v + dt * ay3;
        accel(y + dt * v3, u4, v4, ax4, ay4);
        x += dt / 6.0 * (u + 2.0 * u2 + 2.0 * u3 + u4);
        y += dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        u += dt / 6.0 * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4);
        v += dt / 6.0 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4);
    }
}

// Advances every particle from (x, y, u, v) to (x_end, ...); resting particles stay put.
using AdvanceFn = void (*)(const Physics&, ParticleArrays&, double dt);

// The kernel specialised for this integrator and force set.
AdvanceFn select_advance(IntegratorKind kind, const Effects& effects);

}  // namespace bedload
