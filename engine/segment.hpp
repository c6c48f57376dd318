// Dynamics inside a step, as the contact stages see it. Over the step fraction
// r in [r0, 1] a particle moves either
//  - straight (timing paper/ordered): position a + b r along the chord, velocity
//    interpolated linearly, c + g r (eqs. 6-7); after a contact it keeps its new
//    velocity for the rest of the step (g = 0); or
//  - curved (timing dense): the integrated step, as the cubic Hermite interpolant
//    through the end states and accelerations, or with rk45 as the integrator's own
//    continuous extension over each accepted substep (dense_output.hpp); after a
//    contact the rest of the step is integrated again from the contact state,
//    except for a particle held at rest on the bed (bed_rebound.hpp), which moves
//    straight.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/dense_output.hpp"

namespace bedload {

using Vec2 = Eigen::Vector2d;

struct Segment {
    Vec2 a, b;        // straight: position(r) = a + b r
    Vec2 c, g;        // straight: velocity(r) = c + g r
    double r0 = 0.0;  // where this segment starts in the step
    bool curved = false;
    Vec2 p0, v0, acc0, p1, v1, acc1;  // curved: end states at r0 and 1
    double span = 0.0;                // curved: (1 - r0) dt, the time the segment covers
    // Curved with rk45: pieces [first, first + count) of `pieces`, in time from r0.
    const std::vector<Rk45Piece>* pieces = nullptr;
    std::uint32_t first = 0, count = 0;

    Vec2 position(double r) const {
        if (!curved) return a + b * r;
        if (pieces) return piece_value(r, 0);
        return hermite(r, p0, v0, p1, v1);
    }
    Vec2 velocity(double r) const {
        if (!curved) return c + g * r;
        if (pieces) return piece_value(r, 2);
        return hermite(r, v0, acc0, v1, acc1);
    }
    // The time derivative of velocity(r). Straight motion after a contact has none; a
    // chord (paper and ordered timing) is never asked: straight pairs are solved in
    // closed form.
    Vec2 acceleration(double r) const {
        if (!curved) return Vec2::Zero();
        if (pieces) {
            double theta;
            const Rk45Piece& pc = piece_at(r, theta);
            return Vec2(pc.slope(theta, 2), pc.slope(theta, 3)) / pc.h;
        }
        const double t = (r - r0) / (1.0 - r0), t2 = t * t;
        return (6 * t2 - 6 * t) / span * (v0 - v1) + (3 * t2 - 4 * t + 1) * acc0 +
               (3 * t2 - 2 * t) * acc1;
    }

    // The chord from the step's start to its integrated end.
    static Segment chord(const Vec2& p0, const Vec2& p1, const Vec2& v0, const Vec2& v1) {
        Segment s;
        s.a = p0, s.b = p1 - p0, s.c = v0, s.g = v1 - v0, s.r0 = 0.0;
        return s;
    }
    // Straight motion at velocity `vel` from `p` at fraction r, over a step of length dt.
    static Segment straight(const Vec2& p, const Vec2& vel, double r, double dt) {
        Segment s;
        s.a = p - vel * (dt * r), s.b = vel * dt, s.c = vel, s.g = Vec2::Zero(), s.r0 = r;
        return s;
    }
    // The integrated path from (p, v, acc) at fraction r to (q, w, acc_end) at the step's end.
    static Segment hermite(double r, const Vec2& p, const Vec2& v, const Vec2& acc, const Vec2& q,
                           const Vec2& w, const Vec2& acc_end, double dt) {
        Segment s;
        s.a = p;
        s.b = q - p;  // the chord, for the broad phase
        s.c = v;
        s.g = Vec2::Zero();
        s.r0 = r;
        s.curved = true;
        s.p0 = p, s.v0 = v, s.acc0 = acc, s.p1 = q, s.v1 = w, s.acc1 = acc_end;
        s.span = (1.0 - r) * dt;
        return s;
    }
    // The path integrated by rk45 from fraction r to the step's end: pieces
    // [first, first + count) of `pool`, which must outlive the segment.
    static Segment dense(double r, const std::vector<Rk45Piece>& pool, std::uint32_t first,
                         std::uint32_t count, double dt) {
        Segment s;
        s.r0 = r;
        s.curved = true;
        s.span = (1.0 - r) * dt;
        s.pieces = &pool, s.first = first, s.count = count;
        const Rk45Piece &head = pool[first], &tail = pool[first + count - 1];
        s.a = Vec2(head.c[0][0], head.c[0][1]);
        s.b = Vec2(tail.end[0], tail.end[1]) - s.a;  // the chord, for the broad phase
        s.c = Vec2(head.c[0][2], head.c[0][3]);
        s.g = Vec2::Zero();
        return s;
    }

  private:
    // The piece that covers fraction r, and theta in it.
    // The cubic Hermite curve over [r0, 1] through f0 with slope m0 at r0 and f1 with
    // slope m1 at 1, the slopes per unit time (scaled by the time the segment covers).
    Vec2 hermite(double r, const Vec2& f0, const Vec2& m0, const Vec2& f1, const Vec2& m1) const {
        const double t = (r - r0) / (1.0 - r0), t2 = t * t, t3 = t2 * t;
        return (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * span * m0 + (3 * t2 - 2 * t3) * f1 +
               (t3 - t2) * span * m1;
    }
    // Components `component` and `component + 1` of the rk45 piece's dense output at r.
    Vec2 piece_value(double r, int component) const {
        double theta;
        const Rk45Piece& pc = piece_at(r, theta);
        return Vec2(pc.value(theta, component), pc.value(theta, component + 1));
    }
    const Rk45Piece& piece_at(double r, double& theta) const {
        const double t = (r - r0) / (1.0 - r0) * span;
        std::uint32_t k = first;
        const std::uint32_t last = first + count - 1;
        while (k < last && (*pieces)[k + 1].t0 <= t) ++k;
        const Rk45Piece& pc = (*pieces)[k];
        theta = (t - pc.t0) / pc.h;
        return pc;
    }
};

// The box a segment sweeps from r_min to its end (curved: sampled, then padded).
struct Extent {
    double x_lo, x_hi, y_lo, y_hi;
};
inline Extent extent(const Segment& s, double r_min) {
    const Vec2 p = s.position(r_min), q = s.position(1.0);
    Extent e{std::min(p.x(), q.x()), std::max(p.x(), q.x()), std::min(p.y(), q.y()),
             std::max(p.y(), q.y())};
    if (!s.curved) return e;
    for (int k = 1; k < 16; ++k) {
        const Vec2 m = s.position(r_min + (1.0 - r_min) * k / 16.0);
        e.x_lo = std::min(e.x_lo, m.x()), e.x_hi = std::max(e.x_hi, m.x());
        e.y_lo = std::min(e.y_lo, m.y()), e.y_hi = std::max(e.y_hi, m.y());
    }
    const double pad = 0.05 * std::max(e.x_hi - e.x_lo, e.y_hi - e.y_lo);
    return {e.x_lo - pad, e.x_hi + pad, e.y_lo - pad, e.y_hi + pad};
}

// Earliest r in [r_min, 1] at which |q + w r| reaches `distance` while closing in,
// for relative position q + w r. Returns r_min when already inside and closing in
// (an overlapping pair gets r_c at the segment start: it collides at once), or -1 for no contact.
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

// Earliest r in [r_min, 1] where a smooth gap along curved paths (dense timing)
// reaches 0 while closing in. `rate(r)` is the gap's time derivative, or any positive
// multiple of it, from the paths' velocities; `curvature(r)` its second derivative
// (only its sign at r_min is used). From above, the interval is sampled, grazing dips
// between samples are caught by a golden-section search for the minimum, and the
// crossing is bisected to rounding. Already inside at r_min (gap <= 0), the decision
// is the rate's, not the gap's, whose change over a short probe can be below rounding:
//  - closing in (rate < 0), or at rest on the surface and pressed into it (rate == 0,
//    curvature < 0): r_min (an overlapping pair gets r_c at the segment start: it collides at
//    once);
//  - leaving (just after a contact): the path can come back only where the gap shrinks
//    again, so the first r where rate < 0 is found (sampled, bisected); still inside
//    there, that is the contact; out again, the search from above continues from there.
template <class Gap, class Rate, class Curvature>
double first_zero(const Gap& gap, const Rate& rate, const Curvature& curvature, double r_min) {
    constexpr int kSamples = 16;
    if (1.0 - r_min <= 0.0) return -1.0;
    auto bisect = [&](double lo, double hi) {  // gap(lo) > 0 >= gap(hi)
        for (int k = 0; k < 200 && hi - lo > 1e-16; ++k) {
            const double mid = 0.5 * (lo + hi);
            (gap(mid) > 0.0 ? lo : hi) = mid;
        }
        return hi;
    };
    // The first crossing after r_lo, where the gap is g_lo > 0.
    auto from_above = [&](double r_lo, double g_lo) {
        const double width = 1.0 - r_lo;
        double r_prev2 = r_lo, r_prev = r_lo, g_prev2 = g_lo, g_prev = g_lo;
        for (int k = 1; k <= kSamples; ++k) {
            const double r = r_lo + width * k / kSamples;
            const double gk = gap(r);
            if (gk <= 0.0) return bisect(r_prev, r);
            // A dip between samples: the previous sample is a local minimum above zero.
            if (k >= 2 && g_prev < g_prev2 && g_prev < gk) {
                double lo = r_prev2, hi = r;
                constexpr double phi = 0.6180339887498949;
                double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
                double f1 = gap(x1), f2 = gap(x2);
                for (int it = 0; it < 60 && f1 > 0.0 && f2 > 0.0; ++it) {
                    if (f1 < f2) {
                        hi = x2, x2 = x1, f2 = f1;
                        x1 = hi - phi * (hi - lo), f1 = gap(x1);
                    } else {
                        lo = x1, x1 = x2, f1 = f2;
                        x2 = lo + phi * (hi - lo), f2 = gap(x2);
                    }
                }
                if (f1 <= 0.0) return bisect(r_prev2, x1);
                if (f2 <= 0.0) return bisect(r_prev2, x2);
            }
            r_prev2 = r_prev, g_prev2 = g_prev;
            r_prev = r, g_prev = gk;
        }
        return -1.0;
    };
    const double g_start = gap(r_min);
    if (g_start > 0.0) return from_above(r_min, g_start);
    const double w_start = rate(r_min);
    if (w_start < 0.0 || (w_start == 0.0 && curvature(r_min) < 0.0)) return r_min;
    // Inside and leaving: where does the gap start to shrink again?
    const double width = 1.0 - r_min;
    double lo = r_min, turn = -1.0;
    for (int k = 1; k <= kSamples && turn < 0.0; ++k) {
        const double r = r_min + width * k / kSamples;
        if (rate(r) < 0.0) {
            double hi = r;  // rate(lo) >= 0 > rate(hi)
            for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
                const double mid = 0.5 * (lo + hi);
                (rate(mid) < 0.0 ? hi : lo) = mid;
            }
            turn = hi;
        }
        lo = r;
    }
    if (turn < 0.0) return -1.0;
    const double g_turn = gap(turn);
    return g_turn <= 0.0 ? turn : from_above(turn, g_turn);
}

// When two paths first come within `distance` (pair contacts).
inline double first_touch(const Segment& si, const Segment& sj, const Vec2& shift, double distance,
                          double r_min) {
    if (!si.curved && !sj.curved)
        return first_touch(si.a - sj.a - shift, si.b - sj.b, distance, r_min);
    const double d2 = distance * distance;
    auto dp = [&](double r) { return Vec2(si.position(r) - sj.position(r) - shift); };
    auto dv = [&](double r) { return Vec2(si.velocity(r) - sj.velocity(r)); };
    return first_zero([&](double r) { return dp(r).squaredNorm() - d2; },
                      [&](double r) { return dp(r).dot(dv(r)); },
                      [&](double r) {
                          return dv(r).squaredNorm() +
                                 dp(r).dot(si.acceleration(r) - sj.acceleration(r));
                      },
                      r_min);
}

// When a path first comes within `distance` of a fixed point (a bed grain's centre).
inline double first_touch(const Segment& s, const Vec2& centre, double distance, double r_min) {
    if (!s.curved) return first_touch(s.a - centre, s.b, distance, r_min);
    const double d2 = distance * distance;
    return first_zero([&](double r) { return (s.position(r) - centre).squaredNorm() - d2; },
                      [&](double r) { return (s.position(r) - centre).dot(s.velocity(r)); },
                      [&](double r) {
                          return s.velocity(r).squaredNorm() +
                                 (s.position(r) - centre).dot(s.acceleration(r));
                      },
                      r_min);
}

// When a path first crosses the height `level` downward.
inline double first_descent_to(const Segment& s, double level, double r_min) {
    if (!s.curved) {
        const Vec2 start = s.position(r_min);
        if (s.b.y() >= 0.0) return -1.0;
        if (start.y() <= level) return r_min;
        const double r = r_min + (level - start.y()) / s.b.y();
        return r <= 1.0 ? r : -1.0;
    }
    return first_zero([&](double r) { return s.position(r).y() - level; },
                      [&](double r) { return s.velocity(r).y(); },
                      [&](double r) { return s.acceleration(r).y(); }, r_min);
}

}  // namespace bedload
