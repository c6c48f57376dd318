// Particle-particle collisions (eqs. 5-10) between equal spheres
// colliding as disks of diameter d.
#pragma once
#include "engine/segment.hpp"

namespace bedload {

struct CollisionParams {
    double d;
    double e_p, f_p;       // tangential and normal restitution
    double elastic_below;  // normal approach speed below which f_p = 1 (inelastic collapse)
};

struct PairResponse {
    Vec2 v1, v2;            // outgoing velocities
    bool elastic_fallback;  // f_p replaced by 1
};

// Eq. 10 in vector form, for equal masses: the centre-of-mass velocity is kept; the
// relative velocity's tangential part is scaled by e_p and its normal part by -f_p.
// `normal` is the unit vector from particle 2 to particle 1 (never eq. 9's arctan).
inline PairResponse collide(const CollisionParams& p, const Vec2& v1, const Vec2& v2,
                            const Vec2& normal) {
    const Vec2 centre = 0.5 * (v1 + v2);
    const Vec2 rel = v1 - v2;
    const double rel_n = rel.dot(normal);
    const Vec2 rel_t = rel - rel_n * normal;
    const bool fallback = rel_n < 0.0 && -rel_n < p.elastic_below;
    const double f = fallback ? 1.0 : p.f_p;
    const Vec2 out = p.e_p * rel_t - f * rel_n * normal;
    return {centre + 0.5 * out, centre - 0.5 * out, fallback};
}

// Approaching: the relative velocity points into the contact.
inline bool approaching(const Vec2& v1, const Vec2& v2, const Vec2& normal) {
    return (v1 - v2).dot(normal) < 0.0;
}

}  // namespace bedload
