#include "engine/scheduler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bedload {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
constexpr std::uint32_t kMaxBedContactsPerStep = 16;
std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) {
    return (std::uint64_t(std::min(i, j)) << 32) | std::max(i, j);
}
}  // namespace

ContactScheduler::ContactScheduler(const Scene& scene, const Physics& physics,
                                   const Derived& derived, StreamDomain stream_domain,
                                   bool all_pairs_broad_phase)
    : scene_(scene),
      physics_(physics),
      bed_(scene, derived.stop_speed),
      pair_{physics.d, scene.particles.e_p, scene.particles.f_p, scene.particles.elastic_below},
      domain_(stream_domain),
      seed_(scene.run.seed),
      broad_(all_pairs_broad_phase),
      bed_on_(scene.effects.bed_rebound),
      pairs_on_(scene.effects.particle_collisions),
      paper_mode_(scene.numerics.collision_timing == CollisionTiming::paper),
      dense_mode_(scene.numerics.collision_timing == CollisionTiming::dense) {}

void ContactScheduler::begin_step(ParticleArrays& s, double t, std::vector<Event>& events) {
    const std::size_t n = s.size();
    const double d = physics_.d;
    auto t_start = Clock::now();
    if (pairs_on_) {
        broad_.build(s.x, periodic_);
        // Residual overlap left by the previous step (a check, spec 3).
        for (std::uint32_t i = 0; i < n; ++i) {
            if (s.resting[i]) continue;
            broad_.for_each_in(s.x[i] - d, s.x[i] + d, [&](std::uint32_t j) {
                if (j <= i || s.resting[j]) return;
                const double dx = s.x[i] - s.x[j] - periodic_.image_shift(s.x[i], s.x[j]);
                const double dy = s.y[i] - s.y[j];
                const double gap = d - std::sqrt(dx * dx + dy * dy);
                counters_.max_overlap = std::max(counters_.max_overlap, gap);
            });
        }
    }
    pair_seconds_ += seconds_since(t_start);
    t_start = Clock::now();
    // Relaunch stopped particles with the pick-up velocity, unless that would overlap.
    const double y_pick = scene_.particles.pickup_y_d * d;
    const double u_pick = scene_.particles.pickup_u_ustar * physics_.flow.u_star;
    const double v_pick = scene_.particles.pickup_v_ustar * physics_.flow.u_star;
    for (std::uint32_t i = 0; i < n; ++i) {
        if (!s.resting[i]) continue;
        bool blocked = false;
        if (pairs_on_) {
            broad_.for_each_in(s.x[i] - d, s.x[i] + d, [&](std::uint32_t j) {
                if (j == i || s.resting[j] || blocked) return;
                const double dx = s.x[i] - s.x[j] - periodic_.image_shift(s.x[i], s.x[j]);
                const double dy = y_pick - s.y[j];
                blocked = dx * dx + dy * dy < d * d;
            });
        }
        if (blocked) {
            ++counters_.relaunch_waits;
            continue;
        }
        s.resting[i] = 0;
        s.y[i] = y_pick;
        s.u[i] = u_pick;
        s.v[i] = v_pick;
        s.patch_active[i] = 0;
        ++counters_.relaunches;
        events.push_back(Event{t, EventKind::relaunch, std::int32_t(i), -1, s.x[i], y_pick});
    }
    bed_seconds_ += seconds_since(t_start);
}

void ContactScheduler::grow_hull(std::uint32_t i) {
    const Extent box = extent(seg_[i], seg_[i].r0);
    hull_lo_[i] = std::min(hull_lo_[i], box.x_lo);
    hull_hi_[i] = std::max(hull_hi_[i], box.x_hi);
}

void ContactScheduler::schedule_bed(ParticleArrays& s, std::uint32_t i) {
    if (!bed_on_ || s.resting[i]) return;
    const Segment& sg = seg_[i];
    const double level = bed_.contact_level;
    if (extent(sg, sg.r0).y_lo > level) return;
    Stream rng = stream(s, i);
    if (bed_.model == BedModel::geometric && !s.patch_active[i]) {
        // The centre descends through the contact level: a fresh patch of bed (spec 1.3).
        const double r_cross = first_descent_to(sg, level, sg.r0);
        const double x_cross = sg.position(r_cross >= 0.0 ? r_cross : sg.r0).x();
        s.patch_active[i] = 1;
        s.patch_origin[i] = x_cross - rng.uniform() * bed_.spacing;
        ++s.patch_count[i];
    }
    const BedPatch patch{s.patch_origin[i], s.id[i], s.patch_count[i]};
    const BedContact hit = find_bed_contact(bed_, sg, sg.r0, &patch, rng, s.patch_count[i]);
    if (hit.r < 0.0) return;
    Candidate c{hit.r, 0, i, i, version_[i], version_[i], hit};
    heap_.push_back(c);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<Candidate>());
}

void ContactScheduler::schedule_pair(const ParticleArrays& s, std::uint32_t i, std::uint32_t j) {
    const Segment& si = seg_[i];
    const Segment& sj = seg_[j];
    const Vec2 shift(periodic_.image_shift(s.x[i], s.x[j]), 0.0);
    if (paper_mode_) {
        // Eq. 5 at the end of the step, and at most one collision per pair per step.
        if ((si.position(1.0) - sj.position(1.0) - shift).squaredNorm() >= physics_.d * physics_.d)
            return;
        if (std::binary_search(paper_done_.begin(), paper_done_.end(), pair_key(i, j))) return;
    }
    const double r = first_touch(si, sj, shift, physics_.d, std::max(si.r0, sj.r0));
    if (r < 0.0) return;
    // Paper mode skips a pair whose interpolated velocities already separate; the other
    // modes keep it so that apply_pair can restart both paths there (no overlap is left).
    const Vec2 normal = (si.position(r) - sj.position(r) - shift).normalized();
    if (paper_mode_ && !approaching(si.velocity(r), sj.velocity(r), normal)) return;
    Candidate c{r, 1, std::min(i, j), std::max(i, j), 0, 0, {}};
    c.version_i = version_[c.i];
    c.version_j = version_[c.j];
    heap_.push_back(c);
    std::push_heap(heap_.begin(), heap_.end(), std::greater<Candidate>());
}

void ContactScheduler::schedule_particle(ParticleArrays& s, std::uint32_t i) {
    schedule_bed(s, i);
    if (!pairs_on_ || s.resting[i]) return;
    const double reach = physics_.d + max_excursion_;
    broad_.for_each_in(hull_lo_[i] - reach, hull_hi_[i] + reach, [&](std::uint32_t j) {
        if (j != i && !s.resting[j]) schedule_pair(s, i, j);
    });
}

Segment ContactScheduler::restart(const ParticleArrays& s, std::uint32_t i, double r, const Vec2& p,
                                  const Vec2& vel) {
    if (!dense_mode_) return Segment::straight(p, vel, r, dt_);
    // Dense timing: the motion after a contact is integrated, not straight.
    const double rest = (1.0 - r) * dt_;
    if (rest <= 0.0) return Segment::straight(p, vel, r, dt_);
    if (dynamics_->dense_path) {  // rk45: its own continuous extension (dense_output.hpp)
        const auto first = std::uint32_t(pieces_.size());
        dynamics_->dense_path(physics_, dynamics_->rk45, s, i, rest, p.x(), p.y(), vel.x(), vel.y(),
                              pieces_);
        return Segment::dense(r, pieces_, first, std::uint32_t(pieces_.size()) - first, dt_);
    }
    double x = p.x(), y = p.y(), u = vel.x(), v = vel.y();
    dynamics_->step_one(physics_, dynamics_->rk45, s, i, rest, x, y, u, v);
    Vec2 a0, a1;
    dynamics_->acceleration(physics_, s, i, p.y(), vel.x(), vel.y(), a0.x(), a0.y());
    dynamics_->acceleration(physics_, s, i, y, u, v, a1.x(), a1.y());
    return Segment::hermite(r, p, vel, a0, Vec2(x, y), Vec2(u, v), a1, dt_);
}

void ContactScheduler::apply_bed(ParticleArrays& s, const Candidate& c,
                                 std::vector<Event>& events) {
    const std::uint32_t i = c.i;
    Segment& sg = seg_[i];
    const Vec2 v_in = sg.velocity(c.r);
    if (c.bed.separating) {
        // Continue from here at the interpolated velocity, which leaves the grain; held on
        // the bed (bed_rebound.hpp), straight, since the integrated path would run in again.
        sg = c.bed.held ? Segment::straight(c.bed.position, v_in, c.r, dt_)
                        : restart(s, i, c.r, c.bed.position, v_in);
        ++version_[i];
        grow_hull(i);
        return;
    }
    Vec2 v_out = rebound_velocity(v_in, c.bed.virtual_rebound_angle, bed_.e, bed_.f);
    const double t = t0_ + c.r * dt_;
    ++counters_.bed_impacts;
    if (bed_.model == BedModel::sequence) ++s.patch_count[i];  // next angle of the sequence
    Event ev{t, EventKind::bed_impact, std::int32_t(i), -1, c.bed.position.x(), c.bed.position.y()};
    ev.alpha = c.bed.virtual_rebound_angle;
    ev.u_out = v_out.x();
    ev.v_out = v_out.y();
    events.push_back(ev);
    if (bed_.stopping && saltation_stops(v_out, bed_.stop_speed)) {
        ++counters_.stops;
        events.push_back(
            Event{t, EventKind::stop, std::int32_t(i), -1, c.bed.position.x(), c.bed.position.y()});
        s.resting[i] = 1;
        sg = Segment::straight(c.bed.position, Vec2::Zero(), c.r, dt_);
    } else {
        if (++bed_contacts_[i] > kMaxBedContactsPerStep) {
            // Endless tiny bounces in a hollow (possible only without `stopping`): come to rest.
            ++counters_.pinned;
            v_out = Vec2::Zero();
        }
        sg = restart(s, i, c.r, c.bed.position, v_out);
    }
    ++version_[i];
    grow_hull(i);
}

void ContactScheduler::apply_pair(ParticleArrays& s, const Candidate& c,
                                  std::vector<Event>& events) {
    const std::uint32_t i = c.i, j = c.j;
    Segment& si = seg_[i];
    Segment& sj = seg_[j];
    const double shift = periodic_.image_shift(s.x[i], s.x[j]);
    const Vec2 pi = si.position(c.r), pj = sj.position(c.r);
    const Vec2 pj_image = pj + Vec2(shift, 0.0);
    const Vec2 normal = (pi - pj_image).normalized();
    const Vec2 vi = si.velocity(c.r), vj = sj.velocity(c.r);
    if (!approaching(vi, vj, normal)) {
        // The chords touch while the velocities already separate: no collision, but both
        // continue straight from here so the chords do not run into each other.
        if (paper_mode_) return;
        si = restart(s, i, c.r, pi, vi);
        sj = restart(s, j, c.r, pj, vj);
        ++version_[i];
        ++version_[j];
        grow_hull(i);
        grow_hull(j);
        return;
    }
    const PairResponse out = collide(pair_, vi, vj, normal);

    const double m = physics_.mass;
    Event ev{t0_ + c.r * dt_, EventKind::particle_collision, std::int32_t(i),
             std::int32_t(j), 0.5 * (pi.x() + pj_image.x()), 0.5 * (pi.y() + pj_image.y())};
    const Vec2 p_before = m * (vi + vj), p_after = m * (out.v1 + out.v2);
    const double scale = m * (vi.norm() + vj.norm());
    ev.momentum_error = scale > 0 ? (p_after - p_before).norm() / scale : 0.0;
    const double ke_before = 0.5 * m * (vi.squaredNorm() + vj.squaredNorm());
    const double ke_after = 0.5 * m * (out.v1.squaredNorm() + out.v2.squaredNorm());
    ev.energy_change = ke_after - ke_before;
    // Momentum passed upward: the change of the upper particle's vertical momentum.
    ev.momentum_up = pi.y() >= pj.y() ? m * (out.v1.y() - vi.y()) : m * (out.v2.y() - vj.y());
    ev.elastic_fallback = out.elastic_fallback;
    events.push_back(ev);

    ++counters_.particle_collisions;
    if (out.elastic_fallback) ++counters_.elastic_fallbacks;
    counters_.max_momentum_error = std::max(counters_.max_momentum_error, ev.momentum_error);
    if (ke_before > 0 && ev.energy_change > 1e-12 * ke_before) {
        ++counters_.energy_gains;
        counters_.max_relative_energy_gain =
            std::max(counters_.max_relative_energy_gain, ev.energy_change / ke_before);
    }
    if (paper_mode_) {
        const auto key = pair_key(i, j);
        paper_done_.insert(std::lower_bound(paper_done_.begin(), paper_done_.end(), key), key);
    }
    si = restart(s, i, c.r, pi, out.v1);
    sj = restart(s, j, c.r, pj, out.v2);
    ++version_[i];
    ++version_[j];
    grow_hull(i);
    grow_hull(j);
}

void ContactScheduler::resolve(ParticleArrays& s, double t, double dt, std::vector<Event>& events) {
    const std::size_t n = s.size();
    auto t_start = Clock::now();
    t0_ = t;
    dt_ = dt;
    if (seg_.size() != n) {
        seg_.resize(n);
        version_.resize(n);
        bed_contacts_.resize(n);
        hull_lo_.resize(n);
        hull_hi_.resize(n);
    }
    max_excursion_ = 0.0;
    pieces_.clear();
    for (std::uint32_t i = 0; i < n; ++i) {
        const Vec2 p0(s.x[i], s.y[i]), p1(s.x_end[i], s.y_end[i]);
        const Vec2 v0(s.u[i], s.v[i]), v1(s.u_end[i], s.v_end[i]);
        if (dense_mode_ && !s.resting[i] && dynamics_->dense_path) {
            // rk45: the step integrated again, keeping its continuous extension.
            seg_[i] = restart(s, i, 0.0, p0, v0);
        } else if (dense_mode_ && !s.resting[i]) {
            // The integrated path through both ends: the dense timing of spec 1.4.
            Vec2 a0, a1;
            dynamics_->acceleration(physics_, s, i, p0.y(), v0.x(), v0.y(), a0.x(), a0.y());
            dynamics_->acceleration(physics_, s, i, p1.y(), v1.x(), v1.y(), a1.x(), a1.y());
            seg_[i] = Segment::hermite(0.0, p0, v0, a0, p1, v1, a1, dt);
        } else {
            seg_[i] = Segment::chord(p0, p1, v0, v1);
        }
        version_[i] = 0;
        bed_contacts_[i] = 0;
        const Extent box = extent(seg_[i], 0.0);
        hull_lo_[i] = box.x_lo;
        hull_hi_[i] = box.x_hi;
        max_excursion_ = std::max({max_excursion_, s.x[i] - box.x_lo, box.x_hi - s.x[i]});
    }
    heap_.clear();
    paper_done_.clear();
    for (std::uint32_t i = 0; i < n; ++i) schedule_bed(s, i);
    bed_seconds_ += seconds_since(t_start);
    t_start = Clock::now();
    if (pairs_on_) {
        const double reach = physics_.d + max_excursion_;
        for (std::uint32_t i = 0; i < n; ++i) {
            if (s.resting[i]) continue;
            broad_.for_each_in(hull_lo_[i] - reach, hull_hi_[i] + reach, [&](std::uint32_t j) {
                if (j > i && !s.resting[j]) schedule_pair(s, i, j);
            });
        }
    }

    const std::uint64_t budget = std::uint64_t(scene_.numerics.max_contacts_per_particle) *
                                 std::uint64_t(std::max<std::size_t>(n, 1));
    std::uint64_t processed = 0;
    while (!heap_.empty()) {
        std::pop_heap(heap_.begin(), heap_.end(), std::greater<Candidate>());
        const Candidate c = heap_.back();
        heap_.pop_back();
        if (c.version_i != version_[c.i] || c.version_j != version_[c.j]) continue;  // stale
        if (c.kind == 0) {
            apply_bed(s, c, events);
        } else {
            if (s.resting[c.i] || s.resting[c.j]) continue;
            apply_pair(s, c, events);
        }
        if (++processed > budget)
            throw std::runtime_error(fmt::format(
                "more than {} contacts in the step at t = {:.6g} s ({} per particle); reduce "
                "numerics.dt or raise numerics.max_contacts_per_particle",
                budget, t, scene_.numerics.max_contacts_per_particle));
        // Excursions only grow within a step, so earlier queries stay valid.
        for (std::uint32_t k : {c.i, c.j}) {
            max_excursion_ = std::max({max_excursion_, s.x[k] - hull_lo_[k], hull_hi_[k] - s.x[k]});
        }
        schedule_particle(s, c.i);
        if (c.j != c.i) schedule_particle(s, c.j);
    }
    counters_.max_events_in_step = std::max(counters_.max_events_in_step, processed);
    (pairs_on_ ? pair_seconds_ : bed_seconds_) += seconds_since(t_start);

    for (std::uint32_t i = 0; i < n; ++i) {
        const Vec2 p = seg_[i].position(1.0), vel = seg_[i].velocity(1.0);
        s.x[i] = p.x();
        s.y[i] = p.y();
        s.u[i] = s.resting[i] ? 0.0 : vel.x();
        s.v[i] = s.resting[i] ? 0.0 : vel.y();
        if (p.y() > bed_.contact_level) s.patch_active[i] = 0;
    }
}

}  // namespace bedload
