#include "engine/integrator.hpp"

#include "engine/forces.hpp"

namespace bedload {

namespace {

template <IntegratorKind Kind, bool Drag, bool Gravity, bool Lift>
void advance(const Physics& p, ParticleArrays& s, double dt) {
    const Acceleration<Drag, Gravity, Lift> accel{p};
    const std::size_t n = s.size();
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict u = s.u.data();
    const double* __restrict v = s.v.data();
    double* __restrict xe = s.x_end.data();
    double* __restrict ye = s.y_end.data();
    double* __restrict ue = s.u_end.data();
    double* __restrict ve = s.v_end.data();
#pragma omp parallel for schedule(static) if (n > 4096)
    for (std::size_t i = 0; i < n; ++i) {
        double xi = x[i], yi = y[i], ui = u[i], vi = v[i];
        integrate_one<Kind>(accel, dt, xi, yi, ui, vi);
        xe[i] = xi;
        ye[i] = yi;
        ue[i] = ui;
        ve[i] = vi;
    }
    for (std::size_t i = 0; i < n; ++i)
        if (s.resting[i]) {
            xe[i] = x[i];
            ye[i] = y[i];
            ue[i] = 0.0;
            ve[i] = 0.0;
        }
}

template <IntegratorKind Kind>
AdvanceFn select_forces(const Effects& e) {
    const int key = (e.drag ? 4 : 0) | (e.gravity ? 2 : 0) | (e.lift ? 1 : 0);
    switch (key) {
        case 0:
            return &advance<Kind, false, false, false>;
        case 1:
            return &advance<Kind, false, false, true>;
        case 2:
            return &advance<Kind, false, true, false>;
        case 3:
            return &advance<Kind, false, true, true>;
        case 4:
            return &advance<Kind, true, false, false>;
        case 5:
            return &advance<Kind, true, false, true>;
        case 6:
            return &advance<Kind, true, true, false>;
        default:
            return &advance<Kind, true, true, true>;
    }
}

}  // namespace

AdvanceFn select_advance(IntegratorKind kind, const Effects& effects) {
    switch (kind) {
        case IntegratorKind::euler:
            return select_forces<IntegratorKind::euler>(effects);
        case IntegratorKind::heun:
            return select_forces<IntegratorKind::heun>(effects);
        case IntegratorKind::rk4:
            break;
    }
    return select_forces<IntegratorKind::rk4>(effects);
}

}  // namespace bedload
