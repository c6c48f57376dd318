// Turbulence (optional extension, off by default): each particle sees a velocity
// fluctuation that follows an Ornstein-Uhlenbeck random walk (a Langevin model of
// the fluid velocity along the particle path, e.g. Sawford 1991), with the near-bed
// intensities of Nezu & Nakagawa (1993) and a Lagrangian time scale T.
#pragma once
#include <cmath>

#include "core/scene.hpp"
#include "engine/rng.hpp"
#include "engine/state.hpp"

namespace bedload {

// Two standard normals from two uniforms (Box-Muller), our own mapping.
inline void standard_normals(Stream& rng, double& z1, double& z2) {
    const double u1 = 1.0 - rng.uniform();  // (0, 1]
    const double u2 = rng.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    z1 = r * std::cos(6.283185307179586 * u2);
    z2 = r * std::sin(6.283185307179586 * u2);
}

// Advances every particle's fluctuation by one step: f <- rho f + sigma sqrt(1 - rho^2) z.
// `domain` is the engine's (bed) stream domain; the normals come from the particle's
// turbulence stream (turbulence_domain in rng.hpp) with its own counter, never from
// the stream of its bed phases and rebound angles.
inline void update_turbulence(const Scene& sc, ParticleArrays& s, double dt, StreamDomain domain) {
    const double rho = std::exp(-dt / sc.turbulence.timescale);
    const double spread = std::sqrt(1.0 - rho * rho);
    const double su = sc.turbulence.intensity_u * sc.flow.u_star;
    const double sv = sc.turbulence.intensity_v * sc.flow.u_star;
    for (std::size_t i = 0; i < s.size(); ++i) {
        Stream rng{sc.run.seed, turbulence_domain(domain), s.id(i), &s.turbulence_draws[i]};
        double z1, z2;
        standard_normals(rng, z1, z2);
        s.fluct_u[i] = rho * s.fluct_u[i] + su * spread * z1;
        s.fluct_v[i] = rho * s.fluct_v[i] + sv * spread * z2;
    }
}

}  // namespace bedload
