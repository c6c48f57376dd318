// The bare kernel, the baseline of every engine ratio: RK4 with log-law drag and gravity
// over structure-of-arrays doubles, one vector loop, no contacts and no bookkeeping.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "bench/step_setup.hpp"
#include "core/physics.hpp"
#include "core/simd_math.hpp"
#include "engine/parallel.hpp"

namespace bedload::bench {

// Same equations as engine/forces.hpp and core/flow.hpp: a = k (U(y) - u, -v) - (0, g'),
// k = a|w| + b, U(y) = (u*/kappa) ln(30 (y - y0)/ks), 0 where 30 (y - y0)/ks <= 1: written as
// ln(max(arg, 1)) so that the loop has no branch and calls the vector log.
// Like the engine's kernel it reads the start-of-step state and writes the end-of-step
// arrays, and every step starts from the same saltating states. (Advancing in place with no
// bed, the grains would fall for ever and u decay into subnormal numbers, which are slow.)
struct BareKernel {
    std::vector<double> x, y, u, v, x_end, y_end, u_end, v_end;
    double dt, quad, lin, grav, uk, y0, c30;

    explicit BareKernel(int n) {
        Scene s;
        const Physics p(s);
        dt = s.numerics.dt;
        quad = p.drag_quadratic;
        lin = p.drag_linear;
        grav = p.reduced_gravity;
        uk = p.flow.u_star / p.flow.kappa;
        y0 = p.flow.origin;
        c30 = 30.0 / p.flow.roughness;
        const auto nn = std::size_t(n);
        for (auto* a : {&x, &y, &u, &v, &x_end, &y_end, &u_end, &v_end}) a->resize(nn);
        for (std::size_t i = 0; i < nn; ++i) {
            const InitialState st = slot_state(i, nn, n / kTable1Density, 1);
            x[i] = st.x, y[i] = st.y, u[i] = st.u, v[i] = st.v;
        }
    }

    void step() { step_range(0, x.size()); }  // one thread: the baseline of every ratio

    // Split between the threads of a team (the interleaved ratios' two-thread baseline).
    void step_on_all_threads() {
        const std::size_t n = x.size();
#pragma omp parallel
        {
            const auto t = std::size_t(thread_id()), threads = std::size_t(team_size());
            // Whole vectors to each thread, as the engine's chunks are.
            const auto split = [&](std::size_t k) {
                return std::min(n, (k * n / threads + kSimdLanes - 1) / kSimdLanes * kSimdLanes);
            };
            step_range(split(t), split(t + 1));
        }
    }

    void step_range(std::size_t first, std::size_t last) {
        const double* __restrict px = x.data();
        const double* __restrict py = y.data();
        const double* __restrict pu = u.data();
        const double* __restrict pv = v.data();
        double* __restrict qx = x_end.data();
        double* __restrict qy = y_end.data();
        double* __restrict qu = u_end.data();
        double* __restrict qv = v_end.data();
        const double h = dt, h2 = 0.5 * dt, h6 = dt / 6.0;
        const double a = quad, b = lin, g = grav, k_u = uk, o = y0, c = c30;
#pragma omp simd
        for (std::size_t i = first; i < last; ++i) {
            const auto accel = [&](double yy, double uu, double vv, double& ax, double& ay) {
                const double U = k_u * log(std::max(c * (yy - o), 1.0));
                const double wx = U - uu, wy = -vv;
                const double k = a * std::sqrt(wx * wx + wy * wy) + b;
                ax = k * wx;
                ay = k * wy - g;
            };
            const double y1 = py[i], u1 = pu[i], v1 = pv[i];
            double ax1, ay1, ax2, ay2, ax3, ay3, ax4, ay4;
            accel(y1, u1, v1, ax1, ay1);
            const double u2 = u1 + h2 * ax1, v2 = v1 + h2 * ay1;
            accel(y1 + h2 * v1, u2, v2, ax2, ay2);
            const double u3 = u1 + h2 * ax2, v3 = v1 + h2 * ay2;
            accel(y1 + h2 * v2, u3, v3, ax3, ay3);
            const double u4 = u1 + h * ax3, v4 = v1 + h * ay3;
            accel(y1 + h * v3, u4, v4, ax4, ay4);
            qx[i] = px[i] + h6 * (u1 + 2.0 * u2 + 2.0 * u3 + u4);
            qy[i] = y1 + h6 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
            qu[i] = u1 + h6 * (ax1 + 2.0 * ax2 + 2.0 * ax3 + ax4);
            qv[i] = v1 + h6 * (ay1 + 2.0 * ay2 + 2.0 * ay3 + ay4);
        }
    }
};

}  // namespace bedload::bench
