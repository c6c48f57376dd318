#include "engine/bed_rebound.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace bedload {

BedParams::BedParams(const Scene& sc, double stop_speed_) {
    model = sc.bed.model;
    d = sc.sediment.diameter;
    spacing = sc.bed.spacing_d * d;
    jitter = sc.bed.jitter_d * d;
    e = sc.bed.e;
    f = sc.bed.f;
    alpha_max = sc.bed.alpha_max_deg * 3.14159265358979323846 / 180.0;
    for (double a : sc.bed.alpha_sequence_deg)
        alpha_sequence.push_back(a * 3.14159265358979323846 / 180.0);
    contact_level = 0.5 * d;
    stop_speed = stop_speed_;
    stopping = sc.effects.stopping;
    seed = sc.run.seed;
}

double BedPatch::grain_y(const BedParams& p, std::int64_t k) const {
    const double crest = -0.5 * p.d;
    if (p.jitter == 0.0) return crest;
    // Jitter of grain k of this patch, addressed directly so grains can be visited in any order.
    const std::uint64_t id = (particle << 24) ^ index;
    return crest - p.jitter * random_at(p.seed, StreamDomain::bed_jitter, id, std::uint64_t(k));
}

BedContact find_bed_contact(const BedParams& p, const Segment& seg, double r_min,
                            const BedPatch* patch, Stream& stream, std::uint64_t contact_index) {
    BedContact hit;
    if (p.model != BedModel::geometric) {
        // A flat virtual plane at the contact level, crossed downward.
        const double r = first_descent_to(seg, p.contact_level, r_min);
        if (r < 0.0) return hit;
        hit.r = r;
        hit.position = seg.position(r);
        const double v_normal = seg.velocity(r).y();
        hit.separating = v_normal >= 0.0;
        hit.held = seg.curved && v_normal == 0.0;
        // A held particle draws no angle: it would not be used, and the stream after it
        // leaves again must not depend on how long it sat.
        hit.virtual_rebound_angle =
            hit.held ? 0.0
            : p.model == BedModel::uniform
                ? stream.uniform(-p.alpha_max, p.alpha_max)
                : p.alpha_sequence[std::size_t(contact_index % p.alpha_sequence.size())];
        hit.normal =
            Vec2(-std::sin(hit.virtual_rebound_angle), std::cos(hit.virtual_rebound_angle));
        return hit;
    }
    if (!patch) return hit;
    // Grains near the path: the circles of radius d about their centres.
    const Extent box = extent(seg, r_min);
    if (box.y_lo > p.contact_level) return hit;
    // Only grains whose centre lies within d of the box in x can be touched; the margin
    // (a millionth of a grain) keeps any grain that rounding could bring to the edge.
    const double lo = box.x_lo - p.d, hi = box.x_hi + p.d;
    constexpr double margin = 1e-6;
    const auto k_lo = std::int64_t(std::ceil((lo - patch->origin) / p.spacing - margin));
    const auto k_hi = std::int64_t(std::floor((hi - patch->origin) / p.spacing + margin));
    if (!(k_hi - k_lo < 100000))
        throw std::runtime_error(
            fmt::format("a step spans {} bed grains: the integration diverged (stiff drag?); use "
                        "numerics.integrator: exponential or a smaller numerics.dt",
                        double(k_hi) - double(k_lo)));
    Vec2 best_centre = Vec2::Zero();
    for (std::int64_t k = k_lo; k <= k_hi; ++k) {
        const Vec2 centre(patch->origin + double(k) * p.spacing, patch->grain_y(p, k));
        const double r = first_touch(seg, centre, p.d, r_min);
        if (r < 0.0 || (hit.r >= 0.0 && r >= hit.r)) continue;
        hit.r = r;
        best_centre = centre;
    }
    if (hit.r < 0.0) return hit;
    hit.position = seg.position(hit.r);
    hit.normal = (hit.position - best_centre).normalized();
    hit.virtual_rebound_angle = virtual_rebound_angle(hit.normal);
    // The path runs into the grain but the interpolated velocity already leaves it.
    const double v_normal = seg.velocity(hit.r).dot(hit.normal);
    hit.separating = v_normal >= 0.0;
    hit.held = seg.curved && v_normal == 0.0;
    return hit;
}

}  // namespace bedload
