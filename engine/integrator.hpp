// Integrators: one step of the equations of motion without contacts. The
// contact stages then work on the path from the step's start to its end.
#pragma once
#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "core/scene.hpp"
#include "engine/dense_output.hpp"
#include "engine/state.hpp"

namespace bedload {

struct Physics;

// phi1(z) = (1 - e^-z)/z and phi2(z) = (z - 1 + e^-z)/z^2, accurate down to z = 0.
// Both forms are computed and one selected: a branch around expm1 keeps AVX2 loops scalar
// (with -fno-tree-sink, engine/CMakeLists.txt; tests/check_simd_loops.py).
[[gnu::always_inline]] inline double phi1(double z) {
    const double series = 1.0 - z / 2.0 + z * z / 6.0, closed = -std::expm1(-z) / z;
    return std::abs(z) < 1e-4 ? series : closed;
}
[[gnu::always_inline]] inline double phi2(double z) {
    const double series = 0.5 - z / 6.0 + z * z / 24.0, closed = (z + std::expm1(-z)) / (z * z);
    return std::abs(z) < 1e-3 ? series : closed;
}

// One fixed step of (x, y, u, v)' = (u, v, a(y, u, v)).
template <IntegratorKind Kind, class Accel>
[[gnu::always_inline]] inline void integrate_one(const Accel& accel, double fu, double fv,
                                                 double dt, double& x, double& y, double& u,
                                                 double& v) {
    if constexpr (Kind == IntegratorKind::euler) {
        double ax, ay;
        accel(y, u, v, fu, fv, ax, ay);
        x += dt * u;
        y += dt * v;
        u += dt * ax;
        v += dt * ay;
    } else if constexpr (Kind == IntegratorKind::heun) {
        double ax1, ay1, ax2, ay2;
        accel(y, u, v, fu, fv, ax1, ay1);
        const double u2 = u + dt * ax1, v2 = v + dt * ay1, y2 = y + dt * v;
        accel(y2, u2, v2, fu, fv, ax2, ay2);
        x += 0.5 * dt * (u + u2);
        y += 0.5 * dt * (v + v2);
        u += 0.5 * dt * (ax1 + ax2);
        v += 0.5 * dt * (ay1 + ay2);
    } else if constexpr (Kind == IntegratorKind::exponential) {
        // Exponential midpoint (stiff-safe, second order): the drag rate k and the forcing
        // F are frozen over a stage and the linear ODE u' = -k u + F is solved exactly, so
        // the update is stable for any k dt (drag relaxation time shorter than the step).
        const auto frozen = [&](double h, const auto& f, double& xs, double& ys, double& us,
                                double& vs) {
            const double z = f.k * h, p1 = phi1(z), p2 = phi2(z), decay = std::exp(-z);
            xs = x + u * h * p1 + f.fx * h * h * p2;
            ys = y + v * h * p1 + f.fy * h * h * p2;
            us = u * decay + f.fx * h * p1;
            vs = v * decay + f.fy * h * p1;
        };
        double xm, ym, um, vm;
        frozen(0.5 * dt, accel.linear(y, u, v, fu, fv), xm, ym, um, vm);
        frozen(dt, accel.linear(ym, um, vm, fu, fv), x, y, u, v);
    } else {
        // Classical RK4, the paper's "Runge-Kutta" (assumed).
        const double h2 = 0.5 * dt;
        double ax1, ay1, ax2, ay2, ax3, ay3, ax4, ay4;
        accel(y, u, v, fu, fv, ax1, ay1);
        const double u2 = u + h2 * ax1, v2 = v + h2 * ay1;
        accel(y + h2 * v, u2, v2, fu, fv, ax2, ay2);
        const double u3 = u + h2 * ax2, v3 = v + h2 * ay2;
        accel(y + h2 * v2, u3, v3, fu, fv, ax3, ay3);
        const double u4 = u + dt * ax3, v4 = v + dt * ay3;
        accel(y + dt * v3, u4, v4, fu, fv, ax4, ay4);
        x += dt / 6.0 * (u + 2.0 * u2 + 2.0 * u3 + u4);
        y += dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        u += dt / 6.0 * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4);
        v += dt / 6.0 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4);
    }
}

// Adaptive Dormand-Prince RK5(4) over [0, dt] with per-substep error control
// (Hairer, Norsett & Wanner, Solving ODEs I, II.4). `h` carries the substep size.
// `on_accept`, if given, receives each accepted substep's continuous extension
// (dense_output.hpp); without it none is computed.
struct Rk45Control {
    double rtol, atol;
    int max_substeps;
};

struct NoDenseOutput {
    void operator()(const Rk45Piece&) const {}
};

template <class Accel, class OnAccept = NoDenseOutput>
inline int integrate_rk45(const Accel& accel, const Rk45Control& c, double fu, double fv, double dt,
                          double& h, double& x, double& y, double& u, double& v,
                          const OnAccept& on_accept = OnAccept{}) {
    // Butcher tableau of Dormand & Prince (1980).
    constexpr double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40, a41 = 44.0 / 45,
                     a42 = -56.0 / 15, a43 = 32.0 / 9, a51 = 19372.0 / 6561, a52 = -25360.0 / 2187,
                     a53 = 64448.0 / 6561, a54 = -212.0 / 729, a61 = 9017.0 / 3168,
                     a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                     a65 = -5103.0 / 18656, b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
                     b5 = -2187.0 / 6784, b6 = 11.0 / 84, e1 = 71.0 / 57600, e3 = -71.0 / 16695,
                     e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    double t = 0.0;
    int substeps = 0;
    if (!(h > 0.0) || h > dt) h = dt;
    while (t < dt) {
        if (++substeps > c.max_substeps)
            throw std::runtime_error(
                "rk45 needed more than 100000 substeps in one step; loosen numerics.rtol or "
                "numerics.atol, or reduce numerics.dt");
        const bool last = t + h >= dt * (1 - 1e-12);
        const double hs = last ? dt - t : h;
        // Stages on the state (x, y, u, v) with derivative (u, v, ax, ay).
        double k1[4], k2[4], k3[4], k4[4], k5[4], k6[4], k7[4];
        auto f = [&](double ys, double us, double vs, double* k) {
            k[0] = us;
            k[1] = vs;
            accel(ys, us, vs, fu, fv, k[2], k[3]);
        };
        const double s0[4] = {x, y, u, v};
        auto stage = [&](const double* w, double* k) { f(w[1], w[2], w[3], k); };
        f(y, u, v, k1);
        double w[4];
        for (int q = 0; q < 4; ++q) w[q] = s0[q] + hs * a21 * k1[q];
        stage(w, k2);
        for (int q = 0; q < 4; ++q) w[q] = s0[q] + hs * (a31 * k1[q] + a32 * k2[q]);
        stage(w, k3);
        for (int q = 0; q < 4; ++q) w[q] = s0[q] + hs * (a41 * k1[q] + a42 * k2[q] + a43 * k3[q]);
        stage(w, k4);
        for (int q = 0; q < 4; ++q)
            w[q] = s0[q] + hs * (a51 * k1[q] + a52 * k2[q] + a53 * k3[q] + a54 * k4[q]);
        stage(w, k5);
        for (int q = 0; q < 4; ++q)
            w[q] =
                s0[q] + hs * (a61 * k1[q] + a62 * k2[q] + a63 * k3[q] + a64 * k4[q] + a65 * k5[q]);
        stage(w, k6);
        double next[4];
        for (int q = 0; q < 4; ++q)
            next[q] = s0[q] + hs * (b1 * k1[q] + b3 * k3[q] + b4 * k4[q] + b5 * k5[q] + b6 * k6[q]);
        stage(next, k7);
        double err = 0.0;
        for (int q = 0; q < 4; ++q) {
            const double e =
                hs * (e1 * k1[q] + e3 * k3[q] + e4 * k4[q] + e5 * k5[q] + e6 * k6[q] + e7 * k7[q]);
            const double scale = c.atol + c.rtol * std::max(std::abs(s0[q]), std::abs(next[q]));
            err = std::max(err, std::abs(e) / scale);
        }
        const double grow = err > 0.0 ? 0.9 * std::pow(err, -0.2) : 5.0;
        if (err <= 1.0) {
            if constexpr (!std::is_same_v<OnAccept, NoDenseOutput>) {
                // Dense output of DOPRI5 (dopri5.f: the d coefficients and rcont1..5).
                constexpr double d1 = -12715105075.0 / 11282082432.0,
                                 d3 = 87487479700.0 / 32700410799.0,
                                 d4 = -10690763975.0 / 1880347072.0,
                                 d5 = 701980252875.0 / 199316789632.0,
                                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
                Rk45Piece piece;
                piece.t0 = t;
                piece.h = hs;
                for (int q = 0; q < 4; ++q) {
                    const double dy = next[q] - s0[q], c2 = hs * k1[q] - dy;
                    piece.c[0][q] = s0[q];
                    piece.c[1][q] = dy;
                    piece.c[2][q] = c2;
                    piece.c[3][q] = dy - hs * k7[q] - c2;
                    piece.c[4][q] = hs * (d1 * k1[q] + d3 * k3[q] + d4 * k4[q] + d5 * k5[q] +
                                          d6 * k6[q] + d7 * k7[q]);
                    piece.end[q] = next[q];
                }
                on_accept(piece);
            }
            t = last ? dt : t + hs;
            x = next[0];
            y = next[1];
            u = next[2];
            v = next[3];
            if (!last) h = hs * std::min(5.0, std::max(0.2, grow));
        } else {
            h = hs * std::max(0.2, grow);
        }
    }
    return substeps;
}

// A step that leaves these bounds has diverged (stiff drag), and is caught before the
// contact stages see it: 1000 m/s is far above any bed-load speed.
inline bool within_step_bounds(double dt, double x0, double y0, double x, double y, double u,
                               double v) {
    constexpr double limit = 1e3;  // [m/s]
    return (std::abs(u) < limit) & (std::abs(v) < limit) & (std::abs(x - x0) < limit * dt) &
           (std::abs(y - y0) < limit * dt);
}

// Advances the particles [first, last) of one chunk (parallel.hpp), on the calling thread,
// from (x, y, u, v) to (x_end, ...); resting particles stay put. Returns how many left
// within_step_bounds (0 unless the step diverged).
using AdvanceChunkFn = std::size_t (*)(const Physics&, const Rk45Control&, ParticleArrays&,
                                       double dt, std::size_t first, std::size_t last);
// The same for one particle i starting from the given state (dense contact timing).
using StepOneFn = void (*)(const Physics&, const Rk45Control&, const ParticleArrays&, std::size_t i,
                           double dt, double& x, double& y, double& u, double& v);
// The acceleration particle i would have at the given state (dense output).
using AccelFn = void (*)(const Physics&, const ParticleArrays&, std::size_t i, double y, double u,
                         double v, double& ax, double& ay);
// rk45 only: integrates particle i from the given state over dt, appending the
// continuous extension of every accepted substep to `out` (dense contact timing).
using DensePathFn = void (*)(const Physics&, const Rk45Control&, const ParticleArrays&,
                             std::size_t i, double dt, double x, double y, double u, double v,
                             std::vector<Rk45Piece>& out);

// The kernels specialised for one integrator and one force set.
struct Dynamics {
    AdvanceChunkFn advance_chunk;
    StepOneFn step_one;
    AccelFn acceleration;
    Rk45Control rk45;
    DensePathFn dense_path = nullptr;  // set for rk45 only

    // advance_chunk over every chunk, on the threads (the engine fuses it with the bed
    // candidates' search instead: Engine::integrate).
    std::size_t advance(const Physics& p, const Rk45Control& c, ParticleArrays& s, double dt) const;
};

Dynamics select_dynamics(const Scene& scene);

}  // namespace bedload
