// Bed rebound (eq. 4): the irregular bed as a "virtual rebound plane"
// of inclination alpha, and the stop criterion that ends a saltation.
#pragma once
#include <cstdint>
#include <vector>

#include "core/scene.hpp"
#include "engine/rng.hpp"
#include "engine/segment.hpp"

namespace bedload {

struct BedParams {
    BedModel model;
    double d;                            // grain diameter
    double spacing;                      // lambda d
    double jitter;                       // jitter_d d
    double e, f;                         // tangential and normal restitution
    double alpha_max;                    // [rad], model uniform
    std::vector<double> alpha_sequence;  // [rad], model sequence
    double contact_level;                // d/2: a centre at this height touches a crest
    double stop_speed;                   // v_stop
    bool stopping;
    std::uint64_t seed;

    BedParams(const Scene& sc, double stop_speed_);
};

// Eq. 4: v_out = e (v.t) t - f (v.n) n, with t = (cos a, sin a), n = (-sin a, cos a).
inline Vec2 rebound_velocity(const Vec2& v_in, double virtual_rebound_angle, double e, double f) {
    const Vec2 t(std::cos(virtual_rebound_angle), std::sin(virtual_rebound_angle));
    const Vec2 n(-t.y(), t.x());
    return e * v_in.dot(t) * t - f * v_in.dot(n) * n;
}

// The rebound plane's inclination from the contact normal n = (-sin a, cos a);
// alpha > 0 on a grain's upstream face (n_x < 0).
inline double virtual_rebound_angle(const Vec2& normal) {
    return std::atan2(-normal.x(), normal.y());
}

// Saltation stops when the outgoing vertical speed cannot climb a protrusion.
inline bool saltation_stops(const Vec2& v_out, double stop_speed) {
    return v_out.y() < stop_speed;
}

struct BedContact {
    double r = -1.0;  // step fraction of the contact, < 0 when none
    Vec2 position, normal;
    double virtual_rebound_angle = 0.0;
    bool separating = false;  // no rebound: the path is only straightened here
    // Dense timing: at rest on the bed (no normal velocity) and pressed into it. Eq. 4
    // would give v_out . n = 0 and the integrated path would run in again at once, an
    // endless stream of zero-length contacts: the particle is held, moving straight at
    // its tangential velocity for the rest of the step (as paper and ordered timing do).
    bool held = false;
};

// The patch of bed a particle meets (geometric model): grains of diameter d at
// x = origin + k spacing, centres at y = -d/2 - jitter_k.
struct BedPatch {
    double origin;
    std::uint64_t particle, index;

    double grain_y(const BedParams& p, std::int64_t k) const;
};

// Earliest contact with the bed along `seg` from fraction r_min on. Geometric: the
// first point at distance d from a grain centre. Uniform and sequence: the crossing
// of the contact level, with alpha drawn from `stream` or taken from the fixed
// sequence at `contact_index` (for accuracy studies).
BedContact find_bed_contact(const BedParams& p, const Segment& seg, double r_min,
                            const BedPatch* patch, Stream& stream, std::uint64_t contact_index);

}  // namespace bedload
