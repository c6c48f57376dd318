// Dynamics inside a step, as the contact stages see it: a particle moves along
// a straight chord, position a + b r for the step fraction r in [r0, 1], with
// its velocity interpolated linearly, c + g r (eqs. 6-7). After a contact the
// particle keeps its new velocity for the rest of the step (g = 0).
#pragma once
#include <Eigen/Core>

namespace bedload {

using Vec2 = Eigen::Vector2d;

struct Segment {
    Vec2 a, b;        // position(r) = a + b r
    Vec2 c, g;        // velocity(r) = c + g r
    double r0 = 0.0;  // where this segment starts in the step

    Vec2 position(double r) const { return a + b * r; }
    Vec2 velocity(double r) const { return c + g * r; }

    // The chord from the step's start to its integrated end.
    static Segment chord(const Vec2& p0, const Vec2& p1, const Vec2& v0, const Vec2& v1) {
        return Segment{p0, p1 - p0, v0, v1 - v0, 0.0};
    }
    // Straight motion at velocity `vel` from `p` at fraction r, over a step of length dt.
    static Segment straight(const Vec2& p, const Vec2& vel, double r, double dt) {
        return Segment{p - vel * (dt * r), vel * dt, vel, Vec2::Zero(), r};
    }
};

// Earliest r in [r_min, 1] at which |q + w r| reaches `distance` while closing in,
// for relative position q + w r. Returns r_min when already inside and closing in
// (spec 1.4: an overlapping pair gets r_c at the segment start), or -1 for no contact.
inline double first_touch(const Vec2& q, const Vec2& w, double distance, double r_min) {
    const Vec2 start = q + w * r_min;
    const double closing = start.dot(w);  // < 0 while the distance shrinks
    const double c0 = start.squaredNorm() - distance * distance;
    if (c0 <= 0.0) return closing < 0.0 ? r_min : -1.0;
    if (closing >= 0.0) return -1.0;
    const double aa = w.squaredNorm();
    const double disc = closing * closing - aa * c0;
    if (disc < 0.0) return -1.0;
    // Root of aa s^2 + 2 closing s + c0 = 0 measured from r_min, in the stable form.
    const double s = c0 / (-closing + std::sqrt(disc));
    const double r = r_min + s;
    return r <= 1.0 ? r : -1.0;
}

}  // namespace bedload
