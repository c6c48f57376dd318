#include "engine/integrator.hpp"

#include "engine/forces.hpp"

namespace bedload {

namespace {

template <IntegratorKind Kind, class Accel>
inline void step_particle(const Accel& accel, const Rk45Control& c, double fu, double fv, double dt,
                          double& h, double& x, double& y, double& u, double& v) {
    if constexpr (Kind == IntegratorKind::rk45) {
        integrate_rk45(accel, c, fu, fv, dt, h, x, y, u, v);
    } else {
        (void)c;
        (void)h;
        integrate_one<Kind>(accel, fu, fv, dt, x, y, u, v);
    }
}

template <IntegratorKind Kind, bool Drag, bool Gravity, bool Lift, bool Turbulence>
struct Kernel {
    using Accel = Acceleration<Drag, Gravity, Lift, Turbulence>;

    static void advance(const Physics& p, const Rk45Control& c, ParticleArrays& s, double dt) {
        const Accel accel{p};
        const std::size_t n = s.size();
        const double* __restrict x = s.x.data();
        const double* __restrict y = s.y.data();
        const double* __restrict u = s.u.data();
        const double* __restrict v = s.v.data();
        const double* __restrict fu = s.fluct_u.data();
        const double* __restrict fv = s.fluct_v.data();
        double* __restrict xe = s.x_end.data();
        double* __restrict ye = s.y_end.data();
        double* __restrict ue = s.u_end.data();
        double* __restrict ve = s.v_end.data();
        double* __restrict h = s.substep.data();
#pragma omp parallel for schedule(static) if (n > 32768)
        for (std::size_t i = 0; i < n; ++i) {
            double xi = x[i], yi = y[i], ui = u[i], vi = v[i];
            double fui = 0.0, fvi = 0.0;
            if constexpr (Turbulence) fui = fu[i], fvi = fv[i];
            step_particle<Kind>(accel, c, fui, fvi, dt, h[i], xi, yi, ui, vi);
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

    static void step_one(const Physics& p, const Rk45Control& c, const ParticleArrays& s,
                         std::size_t i, double dt, double& x, double& y, double& u, double& v) {
        const Accel accel{p};
        double h = s.substep[i];
        step_particle<Kind>(accel, c, s.fluct_u[i], s.fluct_v[i], dt, h, x, y, u, v);
    }

    static void acceleration(const Physics& p, const ParticleArrays& s, std::size_t i, double y,
                             double u, double v, double& ax, double& ay) {
        const Accel accel{p};
        accel(y, u, v, s.fluct_u[i], s.fluct_v[i], ax, ay);
    }

    static void dense_path(const Physics& p, const Rk45Control& c, const ParticleArrays& s,
                           std::size_t i, double dt, double x, double y, double u, double v,
                           std::vector<Rk45Piece>& out) {
        const Accel accel{p};
        double h = s.substep[i];
        integrate_rk45(accel, c, s.fluct_u[i], s.fluct_v[i], dt, h, x, y, u, v,
                       [&](const Rk45Piece& piece) { out.push_back(piece); });
    }
};

template <IntegratorKind Kind, bool... Flags>
Dynamics make() {
    using K = Kernel<Kind, Flags...>;
    Dynamics d{&K::advance, &K::step_one, &K::acceleration, {}};
    if constexpr (Kind == IntegratorKind::rk45) d.dense_path = &K::dense_path;
    return d;
}

template <IntegratorKind Kind>
Dynamics select_forces(const Effects& e) {
    const int key =
        (e.drag ? 8 : 0) | (e.gravity ? 4 : 0) | (e.lift ? 2 : 0) | (e.turbulence ? 1 : 0);
    switch (key) {
        case 0:
            return make<Kind, false, false, false, false>();
        case 1:
            return make<Kind, false, false, false, true>();
        case 2:
            return make<Kind, false, false, true, false>();
        case 3:
            return make<Kind, false, false, true, true>();
        case 4:
            return make<Kind, false, true, false, false>();
        case 5:
            return make<Kind, false, true, false, true>();
        case 6:
            return make<Kind, false, true, true, false>();
        case 7:
            return make<Kind, false, true, true, true>();
        case 8:
            return make<Kind, true, false, false, false>();
        case 9:
            return make<Kind, true, false, false, true>();
        case 10:
            return make<Kind, true, false, true, false>();
        case 11:
            return make<Kind, true, false, true, true>();
        case 12:
            return make<Kind, true, true, false, false>();
        case 13:
            return make<Kind, true, true, false, true>();
        case 14:
            return make<Kind, true, true, true, false>();
        default:
            return make<Kind, true, true, true, true>();
    }
}

}  // namespace

Dynamics select_dynamics(const Scene& scene) {
    Dynamics d{};
    switch (scene.numerics.integrator) {
        case IntegratorKind::euler:
            d = select_forces<IntegratorKind::euler>(scene.effects);
            break;
        case IntegratorKind::heun:
            d = select_forces<IntegratorKind::heun>(scene.effects);
            break;
        case IntegratorKind::rk4:
            d = select_forces<IntegratorKind::rk4>(scene.effects);
            break;
        case IntegratorKind::rk45:
            d = select_forces<IntegratorKind::rk45>(scene.effects);
            break;
        case IntegratorKind::exponential:
            d = select_forces<IntegratorKind::exponential>(scene.effects);
            break;
    }
    d.rk45 = Rk45Control{scene.numerics.rtol, scene.numerics.atol, 100000};
    return d;
}

}  // namespace bedload
