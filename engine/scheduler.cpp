#include "engine/scheduler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/parallel.hpp"
#include "engine/sort_by_fraction.hpp"

namespace bedload {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
constexpr std::uint32_t kMaxBedContactsPerStep = 16;
// Brings particle i's fields towards the cache: a contact reads a dozen arrays at one
// index, and without this each is a separate miss (the bed stage at N >= 1e5).
void prefetch_particle(const ParticleArrays& s, std::uint32_t i) {
    for (const std::vector<double>* a :
         {&s.x, &s.y, &s.u, &s.v, &s.x_end, &s.y_end, &s.u_end, &s.v_end})
        prefetch(a->data() + i);
    prefetch(s.contact.data() + i);
    prefetch(s.patch_active.data() + i);
    prefetch(s.resting.data() + i);
}
// The largest x a chord from x_start to x_end can touch another particle at: the
// sweep's reach ahead of a sorted place (the vector pass and its fallback share it).
[[gnu::always_inline]] inline double reach_ahead(double x_start, double x_end, double reach) {
    return std::max(x_start, x_end) + reach;
}
// One member of a pair the sweep tests: its sorted key (start x), its chord's end, and
// the x range it sweeps.
struct SweptSide {
    double key, x_end, y, y_end, lo, hi;
};
// The sweep's tests of a pair of places within reach, b on its image `shift` ahead: the
// x ranges come within d; for chords the swept heights too, and in paper timing
// schedule_pair's end test, with a margin for its rounding (a filter only: schedule_pair
// decides). `overlap_gap2` is the pair's squared gap when it overlaps at the start, else
// inf. All are evaluated and joined without branches: each is a coin toss for the pairs
// swept, and a mispredicted branch cost more than the rest of the test.
[[gnu::always_inline]] inline bool swept_pair_near(const SweptSide& a, const SweptSide& b,
                                                   double shift, bool live, bool chords, bool paper,
                                                   double d, double& overlap_gap2) {
    constexpr double end_margin = 1.0 + 1e-6;  // x + (x_end - x) is x_end to an ulp of x
    const double dx = a.key - b.key - shift, dy = a.y - b.y;
    const double gap2 = dx * dx + dy * dy;
    const bool overlapping = live & (b.key + shift - a.key < d) & (gap2 < d * d);
    overlap_gap2 = overlapping ? gap2 : std::numeric_limits<double>::infinity();
    bool near = live & !(b.lo + shift > a.hi + d) & !(a.lo > b.hi + shift + d);
    if (chords) {
        const bool y_near = !(std::min(b.y, b.y_end) > std::max(a.y, a.y_end) + d) &
                            !(std::min(a.y, a.y_end) > std::max(b.y, b.y_end) + d);
        const double ex = a.x_end - b.x_end - shift, ey = a.y_end - b.y_end;
        const bool ends_near = !paper | (ex * ex + ey * ey < end_margin * d * d);
        near = near & y_near & ends_near;
    }
    return near;
}
// How far ahead of the particle being handled its successors are prefetched.
constexpr std::size_t kPrefetchAhead = 6;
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
      dense_mode_(scene.numerics.collision_timing == CollisionTiming::dense) {
    found_.resize(std::size_t(max_threads()));
    scratch_.resize(std::size_t(max_threads()));
    for (Scratch& sc : scratch_) sc.size_for_chunks();
    lanes_.resize(1);
}

void ContactScheduler::Lane::reserve(std::size_t records, std::size_t contacts) {
    paths.reserve(records);
    touched.reserve(records);
    pool.reserve(4 * contacts);
    initial.reserve(2 * contacts);
    sorted.reserve(2 * contacts);
    bucket_start.reserve(2 * contacts + 1);
    heap.reserve(2 * contacts);
    paper_done.reserve(contacts / 4);  // collisions are a fraction of the contacts
    found.reserve(64);
    events.reserve(2 * contacts);
    event_keys.reserve(2 * contacts);
    saved.reserve(contacts);
    saved_end.reserve(records);
}

void ContactScheduler::Lane::clear() {
    paths.clear();
    touched.clear();
    pool.clear();
    initial.clear();
    heap.clear();
    initial_next = 0;
    paper_done.clear();
    found.clear();
    events.clear();
    event_keys.clear();
    saved.clear();
    saved_end.clear();
    run_starts.clear();
    counters = ContactCounters{};
    processed = 0;
    conflict = false;
}

bool ContactScheduler::Lane::pop(HeapKey& next) {
    const bool from_initial = initial_next < initial.size();
    if (!from_initial && heap.empty()) return false;
    if (from_initial && (heap.empty() || heap.front() > initial[initial_next])) {
        next = initial[initial_next++];
        return true;
    }
    std::pop_heap(heap.begin(), heap.end(), std::greater<HeapKey>());
    next = heap.back();
    heap.pop_back();
    return true;
}

void ContactScheduler::reserve(std::size_t n) {
    const std::size_t contacts = 256 + n / 8;  // ~50x the table-1 contacts per step
    path_of_.assign(n, -1);
    relaunch_order_.reserve(n);
    // Lane 0 can hold every contact of the step; further lanes (threads) share them.
    const std::size_t threads = std::size_t(max_threads());
    lanes_.resize(threads);
    lanes_[0].reserve(dense_mode_ ? n + contacts : contacts, contacts);
    for (std::size_t l = 1; l < threads; ++l) lanes_[l].reserve(contacts, contacts);
    found_.resize(std::size_t(max_threads()));
    for (auto& found : found_) found.reserve(contacts);
    scratch_.resize(std::size_t(max_threads()));
    for (Scratch& sc : scratch_) sc.size_for_chunks();
    const std::size_t tiles = std::max<std::size_t>(2, n / tile_places_);
    for (auto* a : {&tiles_.cuts, &tiles_.begin, &tiles_.ready, &tiles_.owner, &tiles_.run_order})
        a->reserve(tiles);
    tiles_.group.reserve(threads + 1);
    tiles_.threads.resize(threads);
    for (Tiles::Thread& own : tiles_.threads) {
        own.bed_head.reserve(tiles);
        own.bed_tail.reserve(tiles);
        own.bed_link.reserve(contacts);
        own.found.reserve(contacts / threads);
    }
    for (Lane& L : lanes_) L.run_starts.reserve(tiles + 1);
}

void ContactScheduler::begin_step(ParticleArrays& s, double t, double dt,
                                  std::vector<Event>& events) {
    const std::size_t n = s.size();
    clear_step(n);
    t0_ = t;
    dt_ = dt;
    const double d = physics_.d;
    auto t_start = Clock::now();
    if (pairs_on_) broad_.build(s.x, periodic_);
    pair_seconds_ += seconds_since(t_start);
    t_start = Clock::now();
    // Relaunch stopped particles with the pick-up velocity, unless that would overlap.
    const double y_pick = scene_.particles.pickup_y_d * d;
    const double u_pick = scene_.particles.pickup_u_ustar * physics_.flow.u_star;
    const double v_pick = scene_.particles.pickup_v_ustar * physics_.flow.u_star;
    // Resting particles are few: memchr finds them a vector at a time.
    const std::uint8_t* resting = s.resting.data();
    const auto next_resting = [&](std::size_t from) {
        const void* hit = from < n ? std::memchr(resting + from, 1, n - from) : nullptr;
        return hit ? std::size_t(static_cast<const std::uint8_t*>(hit) - resting) : n;
    };
    // In the order of the particles' numbers, not of their slots (a relaunch can block
    // the next one), so that a sort of the storage changes nothing.
    relaunch_order_.clear();
    for (std::size_t k = next_resting(0); k < n; k = next_resting(k + 1))
        relaunch_order_.push_back(std::uint32_t(k));
    std::sort(relaunch_order_.begin(), relaunch_order_.end(),
              [&](std::uint32_t a, std::uint32_t b) { return s.id(a) < s.id(b); });
    for (const std::uint32_t i : relaunch_order_) {
        bool blocked = false;
        if (pairs_on_) {
            broad_.for_each_near(i, s.x[i] - d, s.x[i] + d, [&](std::uint32_t j) {
                if (s.resting[j] || blocked) return;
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
        events.push_back(Event{.t = t,
                               .kind = EventKind::relaunch,
                               .i = std::int32_t(s.id(i)),
                               .j = -1,
                               .x = s.x[i],
                               .y = y_pick,
                               .slot_i = std::int32_t(i)});
    }
    bed_seconds_ += seconds_since(t_start);
    t_start = Clock::now();
    tiles_.active = cut_tiles(s);
    pair_seconds_ += seconds_since(t_start);
}

Segment ContactScheduler::chord(const ParticleArrays& s, std::uint32_t i) const {
    return Segment::chord(Vec2(s.x[i], s.y[i]), Vec2(s.x_end[i], s.y_end[i]), Vec2(s.u[i], s.v[i]),
                          Vec2(s.u_end[i], s.v_end[i]));
}

ContactScheduler::Path& ContactScheduler::touch(Lane& L, const ParticleArrays& s, std::uint32_t i) {
    if (path_of_[i] >= 0) return L.paths[std::size_t(path_of_[i] & kIndexMask)];
    Path p;
    p.seg = chord(s, i);
    p.lo = std::min(s.x[i], s.x_end[i]);
    p.hi = std::max(s.x[i], s.x_end[i]);
    const auto lane = std::int32_t(&L - lanes_.data());
    path_of_[i] = (lane << kLaneShift) | std::int32_t(L.paths.size());
    L.paths.push_back(p);
    L.touched.push_back(i);
    return L.paths.back();
}

void ContactScheduler::replace_path(Lane& L, ParticleArrays& s, std::uint32_t i,
                                    const Segment& seg) {
    Path& p = touch(L, s, i);
    p.seg = seg;
    ++p.version;
    const Extent box = extent(seg, seg.r0);
    p.lo = std::min(p.lo, box.x_lo);
    p.hi = std::max(p.hi, box.x_hi);
}

void ContactScheduler::save(Lane& L, const ParticleArrays& s, std::uint32_t i) {
    // Before its first contact of the step a particle has no record (paper and ordered
    // timing), so that is when its fields are saved; one lane is never undone.
    if (!undoable_ || path_of_[i] >= 0) return;
    L.saved.push_back(Saved{i, s.resting[i], s.patch_active[i], s.contact[i]});
}

void ContactScheduler::push(Lane& L, const Candidate& c) {
    L.heap.push_back(key_of(c, std::uint32_t(L.pool.size())));
    L.pool.push_back(c);
    std::push_heap(L.heap.begin(), L.heap.end(), std::greater<HeapKey>());
}

void ContactScheduler::schedule_bed(ParticleArrays& s, std::uint32_t i,
                                    std::vector<Candidate>& out) {
    if (!bed_on_ || s.resting[i]) return;
    const Segment sg = path(s, i);
    const double level = bed_.contact_level;
    if (extent(sg, sg.r0).y_lo > level) return;
    Stream rng = stream(s, i);
    if (bed_.model == BedModel::geometric && !s.patch_active[i]) {
        // The centre descends through the contact level: a fresh patch of bed (spec 1.3).
        const double r_cross = first_descent_to(sg, level, sg.r0);
        const double x_cross = sg.position(r_cross >= 0.0 ? r_cross : sg.r0).x();
        s.patch_active[i] = 1;
        ContactFields& f = s.contact[i];
        f.patch_origin = x_cross - rng.uniform() * bed_.spacing;
        ++f.patch_count;
    }
    const ContactFields& f = s.contact[i];
    const BedPatch patch{f.patch_origin, f.id, f.patch_count};
    const BedContact hit = find_bed_contact(bed_, sg, sg.r0, &patch, rng, f.patch_count);
    if (hit.r < 0.0) return;
    const std::uint32_t v = version(i);
    const auto number = std::uint32_t(f.id);
    out.push_back(Candidate{hit.r, 0, i, i, number, number, v, v, hit});
}

void ContactScheduler::schedule_pair(const ParticleArrays& s, const PairSet& paper_done,
                                     std::uint32_t i, std::uint32_t j,
                                     std::vector<Candidate>& out) const {
    const Vec2 shift(periodic_.image_shift(s.x[i], s.x[j]), 0.0);
    if (paper_mode_) {
        // Eq. 5 at the end of the step, and at most one collision per pair per step. Most
        // pairs fail the first test, which needs only the end positions.
        if ((end_position(s, i) - end_position(s, j) - shift).squaredNorm() >=
            physics_.d * physics_.d)
            return;
        if (paper_done.contains(PairSet::key(i, j))) return;
    }
    const Segment si = path(s, i);
    const Segment sj = path(s, j);
    const double r = first_touch(si, sj, shift, physics_.d, std::max(si.r0, sj.r0));
    if (r < 0.0) return;
    // Paper mode skips a pair whose interpolated velocities already separate; the other
    // modes keep it so that apply_pair can restart both paths there (no overlap is left).
    const Vec2 normal = (si.position(r) - sj.position(r) - shift).normalized();
    if (paper_mode_ && !approaching(si.velocity(r), sj.velocity(r), normal)) return;
    // The roles in the collision by particle number, not by slot: the response is not
    // bitwise symmetric in them, and a sort of the storage changes the slots.
    if (s.id(j) < s.id(i)) std::swap(i, j);
    out.push_back(Candidate{
        r, 1, i, j, std::uint32_t(s.id(i)), std::uint32_t(s.id(j)), version(i), version(j), {}});
}

void ContactScheduler::schedule_particle(Lane& L, ParticleArrays& s, std::uint32_t i) {
    std::vector<Candidate>& found = L.found;
    found.clear();
    schedule_bed(s, i, found);
    if (pairs_on_ && !s.resting[i]) {
        // A partner's path ends at most max_excursion ahead of its start x and begins at
        // most max_upstream behind it: those behind i are sought max_excursion farther
        // back, those ahead only max_upstream farther on.
        const double d = physics_.d;
        const double lo = hull_lo(s, i) - d - L.max_excursion;
        const double hi = hull_hi(s, i) + d + L.max_upstream;
        const bool alone = !undoable_;
        broad_.for_each_near(i, lo, hi, [&](std::uint32_t j) {
            // Another lane's particle is off limits (it may be changing right now).
            if (!alone && !in_lane(L, broad_.place(j))) {
                L.conflict = true;
                return;
            }
            if (!s.resting[j]) schedule_pair(s, L.paper_done, i, j, found);
        });
    }
    for (const Candidate& c : found) push(L, c);
    found.clear();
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

void ContactScheduler::apply_bed(Lane& L, ParticleArrays& s, const Candidate& c,
                                 const HeapKey& key) {
    const std::uint32_t i = c.i;
    save(L, s, i);
    const Vec2 v_in = path(s, i).velocity(c.r);
    if (c.bed.separating) {
        // Continue from here at the interpolated velocity, which leaves the grain; held on
        // the bed (bed_rebound.hpp), straight, since the integrated path would run in again.
        replace_path(L, s, i,
                     c.bed.held ? Segment::straight(c.bed.position, v_in, c.r, dt_)
                                : restart(s, i, c.r, c.bed.position, v_in));
        return;
    }
    Vec2 v_out = rebound_velocity(v_in, c.bed.virtual_rebound_angle, bed_.e, bed_.f);
    const double t = t0_ + c.r * dt_;
    ++L.counters.bed_impacts;
    if (bed_.model == BedModel::sequence) ++s.contact[i].patch_count;  // next angle of the sequence
    Event ev{.t = t,
             .kind = EventKind::bed_impact,
             .i = std::int32_t(c.number_i),
             .j = -1,
             .x = c.bed.position.x(),
             .y = c.bed.position.y(),
             .alpha = c.bed.virtual_rebound_angle,
             .u_out = v_out.x(),
             .v_out = v_out.y(),
             .slot_i = std::int32_t(i)};
    L.emit(ev, key);
    if (bed_.stopping && saltation_stops(v_out, bed_.stop_speed)) {
        ++L.counters.stops;
        L.emit(Event{.t = t,
                     .kind = EventKind::stop,
                     .i = ev.i,
                     .j = -1,
                     .x = ev.x,
                     .y = ev.y,
                     .slot_i = ev.slot_i},
               key);
        s.resting[i] = 1;
        replace_path(L, s, i, Segment::straight(c.bed.position, Vec2::Zero(), c.r, dt_));
    } else {
        if (++touch(L, s, i).bed_contacts > kMaxBedContactsPerStep) {
            // Endless tiny bounces in a hollow (possible only without `stopping`): come to rest.
            ++L.counters.pinned;
            v_out = Vec2::Zero();
        }
        replace_path(L, s, i, restart(s, i, c.r, c.bed.position, v_out));
    }
}

void ContactScheduler::apply_pair(Lane& L, ParticleArrays& s, const Candidate& c,
                                  const HeapKey& key) {
    const std::uint32_t i = c.i, j = c.j;
    save(L, s, i);
    save(L, s, j);
    const Segment si = path(s, i);
    const Segment sj = path(s, j);
    const double shift = periodic_.image_shift(s.x[i], s.x[j]);
    const Vec2 pi = si.position(c.r), pj = sj.position(c.r);
    const Vec2 pj_image = pj + Vec2(shift, 0.0);
    const Vec2 normal = (pi - pj_image).normalized();
    const Vec2 vi = si.velocity(c.r), vj = sj.velocity(c.r);
    if (!approaching(vi, vj, normal)) {
        // The chords touch while the velocities already separate: no collision, but both
        // continue straight from here so the chords do not run into each other.
        if (paper_mode_) return;
        replace_path(L, s, i, restart(s, i, c.r, pi, vi));
        replace_path(L, s, j, restart(s, j, c.r, pj, vj));
        return;
    }
    const PairResponse out = collide(pair_, vi, vj, normal);

    const double m = physics_.mass;
    Event ev{.t = t0_ + c.r * dt_,
             .kind = EventKind::particle_collision,
             .i = std::int32_t(c.number_i),
             .j = std::int32_t(c.number_j),
             .x = 0.5 * (pi.x() + pj_image.x()),
             .y = 0.5 * (pi.y() + pj_image.y()),
             .slot_i = std::int32_t(i),
             .slot_j = std::int32_t(j)};
    const Vec2 p_before = m * (vi + vj), p_after = m * (out.v1 + out.v2);
    const double scale = m * (vi.norm() + vj.norm());
    ev.momentum_error = scale > 0 ? (p_after - p_before).norm() / scale : 0.0;
    const double ke_before = 0.5 * m * (vi.squaredNorm() + vj.squaredNorm());
    const double ke_after = 0.5 * m * (out.v1.squaredNorm() + out.v2.squaredNorm());
    ev.energy_change = ke_after - ke_before;
    // Momentum passed upward: the change of the upper particle's vertical momentum.
    ev.momentum_up = pi.y() >= pj.y() ? m * (out.v1.y() - vi.y()) : m * (out.v2.y() - vj.y());
    ev.elastic_fallback = out.elastic_fallback;
    L.emit(ev, key);

    ++L.counters.particle_collisions;
    if (out.elastic_fallback) ++L.counters.elastic_fallbacks;
    L.counters.max_momentum_error = std::max(L.counters.max_momentum_error, ev.momentum_error);
    if (ke_before > 0 && ev.energy_change > 1e-12 * ke_before) {
        ++L.counters.energy_gains;
        L.counters.max_relative_energy_gain =
            std::max(L.counters.max_relative_energy_gain, ev.energy_change / ke_before);
    }
    if (paper_mode_) L.paper_done.insert(PairSet::key(i, j));
    replace_path(L, s, i, restart(s, i, c.r, pi, out.v1));
    replace_path(L, s, j, restart(s, j, c.r, pj, out.v2));
}

void ContactScheduler::prepare_dense(ParticleArrays& s) {
    // The integrated paths are records already: the largest excursion in x, and the bed
    // contacts of every particle, in one pass in index order.
    max_excursion_ = max_over_chunks(s.size(), 0.0, [&](std::size_t first, std::size_t last) {
        std::vector<Candidate>& found = found_[std::size_t(thread_id())];
        double worst = 0.0;
        for (std::size_t k = first; k < last; ++k) {
            const auto i = std::uint32_t(k);
            worst = std::max({worst, s.x[i] - hull_lo(s, i), hull_hi(s, i) - s.x[i]});
            if (bed_on_) schedule_bed(s, i, found);
        }
        return worst;
    });
}

double ContactScheduler::find_bed_candidates(ParticleArrays& s, std::size_t first,
                                             std::size_t last) {
    // Paper and ordered timing: every path is still its chord, so both questions are
    // branch-free passes over the chunk, and only the picked particles do scalar work.
    // Most particles are in flight above the bed, and the chord's low end says so.
    if (dense_mode_) return 0.0;
    const double level = bed_.contact_level;
    const double* __restrict x = s.x.data();
    const double* __restrict xe = s.x_end.data();
    const double* __restrict y = s.y.data();
    const double* __restrict ye = s.y_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    double worst = 0.0, upstream = 0.0;
#pragma omp simd reduction(max : worst, upstream)
    for (std::size_t i = first; i < last; ++i) {
        worst = std::max(worst, std::abs(xe[i] - x[i]));
        upstream = std::max(upstream, x[i] - xe[i]);
    }
    Scratch& sc = scratch_[std::size_t(thread_id())];
    sc.upstream = std::max(sc.upstream, upstream);
    if (!bed_on_) return worst;
    std::uint32_t* picked = sc.picked.data();
    std::size_t count = 0;
    for (std::size_t i = first; i < last; ++i) {
        picked[count] = std::uint32_t(i);
        count += (std::min(y[i], ye[i]) <= level) & (resting[i] == 0);
    }
    std::vector<Candidate>& found = found_[std::size_t(thread_id())];
    for (std::size_t c = 0; c < count; ++c) {
        if (c + kPrefetchAhead < count) {
            prefetch_particle(s, picked[c + kPrefetchAhead]);
            prefetch(&path_of_[picked[c + kPrefetchAhead]]);  // path() reads it first
        }
        schedule_bed(s, picked[c], found);
    }
    return worst;
}

void ContactScheduler::find_pair_candidates(const ParticleArrays& s) {
    if (!pairs_on_) return;
    // The residual overlap left by the previous step (a check, spec 3) is measured on
    // the same sweep, at the start positions.
    const double upstream = pass_upstream();
    counters_.max_overlap = max_over_chunks(
        s.size(), counters_.max_overlap,
        [&](std::size_t first, std::size_t last) {
            return sweep_places(s, first, last, max_excursion_, upstream,
                                scratch_[std::size_t(thread_id())],
                                found_[std::size_t(thread_id())]);
        },
        Share::balanced);
}

std::uint64_t ContactScheduler::chunks_swept_by_offset() const {
    std::uint64_t sum = 0;
    for (const Scratch& sc : scratch_) sum += sc.chunks_by_offset;
    return sum;
}

std::uint64_t ContactScheduler::places_swept_past_offsets() const {
    std::uint64_t sum = 0;
    for (const Scratch& sc : scratch_) sum += sc.places_past_offsets;
    return sum;
}

template <class Pair>
[[gnu::noinline]] std::size_t ContactScheduler::sweep_by_offset(
    const ParticleArrays& s, std::size_t first, std::size_t width, Scratch& sc,
    std::vector<Candidate>& found, double& closest, Pair&& pair) const {
    // The pairs by offset (dense chunks). A vector pass per offset o tests every place against
    // the one o places ahead, on place-ordered copies of what the test reads (no gather
    // in the pass, no branch per pair). A place's partners are the places ahead of it
    // up to the first out of reach (the keys are sorted), so its last in-reach offset
    // ends its sweep. Past kSweepOffsets, or once few places still have partners, the
    // rest go one place at a time. The order in which pairs are found does not matter:
    // the candidates are ordered by (r, kind, numbers) alone.
    const double d = physics_.d;
    const PairSet no_pairs_done;
    const std::uint32_t* __restrict place_order = broad_.order().data() + first;
    const double* __restrict place_key = broad_.keys().data() + first;
    const double* __restrict xe = s.x_end.data();
    const double* __restrict y = s.y.data();
    const double* __restrict ye = s.y_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    const double* __restrict hi = sc.reach_hi.data();
    std::uint32_t* __restrict picked = sc.picked.data();
    const std::size_t n = s.size();
    constexpr std::size_t offsets = kSweepOffsets;
    // The places whose partners up to offsets + 1 ahead all lie before the end of the
    // order; the last few places of the order are swept one at a time (images).
    const std::size_t width_v =
        n > first + offsets + 1 ? std::min(width, n - first - (offsets + 1)) : 0;
    std::size_t next_offset = 1;  // the first offset no vector pass covered
    if (width_v > 0) {
        double* __restrict pxe = sc.place_x_end.data();
        double* __restrict py = sc.place_y.data();
        double* __restrict pye = sc.place_y_end.data();
        std::uint8_t* __restrict live = sc.place_live.data();
        std::uint8_t* __restrict near = sc.near.data();
        const std::size_t span = width_v + offsets;
#pragma omp simd
        for (std::size_t c = 0; c < span; ++c) {
            const std::uint32_t i = place_order[c];
            pxe[c] = xe[i];
            py[c] = y[i];
            pye[c] = ye[i];
        }
        for (std::size_t c = 0; c < span; ++c) live[c] = resting[place_order[c]] == 0;
        std::memset(near + width_v, 0, 8);  // the last word's flags past width_v
        const bool paper = paper_mode_;
        double nearest = closest;
        for (std::size_t o = 1; o <= offsets; ++o) {
            next_offset = o + 1;
            double remaining = 0.0;  // places with partners past o (a double: GCC 12)
#pragma omp simd reduction(min : nearest) reduction(+ : remaining)
            for (std::size_t c = 0; c < width_v; ++c) {
                const std::size_t m = c + o;
                const bool in_reach = place_key[m] <= hi[c];
                const bool both = in_reach & (live[c] != 0) & (live[m] != 0);
                const SweptSide a{place_key[c],
                                  pxe[c],
                                  py[c],
                                  pye[c],
                                  std::min(place_key[c], pxe[c]),
                                  std::max(place_key[c], pxe[c])};
                const SweptSide b{place_key[m],
                                  pxe[m],
                                  py[m],
                                  pye[m],
                                  std::min(place_key[m], pxe[m]),
                                  std::max(place_key[m], pxe[m])};
                double gap2;
                near[c] = swept_pair_near(a, b, 0.0, both, true, paper, d, gap2);
                nearest = std::min(nearest, gap2);
                remaining += (live[c] != 0) & (place_key[m + 1] <= hi[c]) ? 1.0 : 0.0;
            }
            // The near places, eight flags at a time: most words are all zero.
            std::size_t pairs = 0;
            for (std::size_t c = 0; c < width_v; c += 8) {
                std::uint64_t flags;
                std::memcpy(&flags, near + c, sizeof flags);
                for (; flags != 0; flags &= flags - 1)
                    picked[pairs++] = std::uint32_t(c + std::size_t(__builtin_ctzll(flags)) / 8);
            }
            for (std::size_t q = 0; q < pairs; ++q)
                schedule_pair(s, no_pairs_done, place_order[picked[q]], place_order[picked[q] + o],
                              found);
            if (remaining * 8.0 < double(width_v)) break;  // few: one at a time
        }
        closest = nearest;
        // The places with partners past the last vector pass.
        std::size_t rest = 0;
        for (std::size_t c = 0; c < width_v; ++c) {
            picked[rest] = std::uint32_t(c);
            rest += (live[c] != 0) & (place_key[c + next_offset] <= hi[c]);
        }
        ++sc.chunks_by_offset;
        sc.places_past_offsets += rest;
        for (std::size_t q = 0; q < rest; ++q) {
            const std::size_t k = first + picked[q];
            broad_.sweep_from(k, hi[picked[q]], pair, k + next_offset);
        }
    }
    return width_v;
}

double ContactScheduler::sweep_places(const ParticleArrays& s, std::size_t first, std::size_t last,
                                      double excursion, double upstream, Scratch& sc,
                                      std::vector<Candidate>& found) const {
    const double d = physics_.d;
    const double window = d + 2.0 * excursion;
    const std::uint32_t* order = broad_.order().data();
    const double* keys = broad_.keys().data();
    constexpr double inf = std::numeric_limits<double>::infinity();
    const PairSet no_pairs_done;  // no collision yet this step
    // The residual overlap from the closest overlapping pair: d - sqrt(g) falls as g
    // grows, in rounded arithmetic too, so one square root gives the largest (not one a
    // pair: in dense flows every place meets a few).
    double closest = inf;
    const auto overlap = [&] { return closest < inf ? d - std::sqrt(closest) : 0.0; };
    const double* __restrict xe = s.x_end.data();
    const double* __restrict y = s.y.data();
    const double* __restrict ye = s.y_end.data();
    const std::uint8_t* __restrict resting = s.resting.data();
    // A pair of places within reach, with its particles' swept x ranges: the residual
    // overlap at the start, then the candidate's tests (swept_pair_near). Resting
    // particles are no one's partners.
    const auto visit = [&](std::size_t k, std::size_t m, double shift, double lo_i, double hi_i,
                           double lo_j, double hi_j, bool chords) __attribute__((always_inline)) {
        const std::uint32_t i = order[k], j = order[m];
        const bool live = (resting[i] | resting[j]) == 0;
        double gap2;
        const bool near = swept_pair_near(SweptSide{keys[k], xe[i], y[i], ye[i], lo_i, hi_i},
                                          SweptSide{keys[m], xe[j], y[j], ye[j], lo_j, hi_j}, shift,
                                          live, chords, paper_mode_, d, gap2);
        closest = std::min(closest, gap2);
        if (near) schedule_pair(s, no_pairs_done, i, j, found);
    };
    if (!dense_mode_) {
        // No particle has a record yet: every path is its chord, and x_start is
        // the sorted key, so the sweep reads only the keys and x_end. A partner's range
        // starts at most `upstream` behind its key, so a place need look no further ahead
        // than its own range's end plus d and that: most chords go downstream, and the
        // largest excursion either way would look ahead one more excursion.
        const double chord_reach = d + upstream;
        const auto pair = [&](std::size_t k, std::size_t m, double shift)
            __attribute__((always_inline)) {
            const std::uint32_t i = order[k], j = order[m];
            visit(k, m, shift, std::min(keys[k], xe[i]), std::max(keys[k], xe[i]),
                  std::min(keys[m], xe[j]), std::max(keys[m], xe[j]), true);
        };
        const auto limit = [&](std::size_t k) {
            const std::uint32_t i = order[k];
            return resting[i] ? -inf : reach_ahead(keys[k], xe[i], chord_reach);
        };
        if (broad_.sweeps_all(window)) {
            broad_.sweep_pairs(first, last, window, limit, pair);
            return overlap();
        }
        // A vector pass computes every reach, and a branch-free pass picks the places
        // whose next neighbour lies within it. In a dilute layer most places have no one
        // within reach ahead, and only the picked ones are swept, one at a time. In a
        // dense one (a quarter picked or more) the chunk goes by offset instead
        // (sweep_by_offset): as a place at a time it took 28 % of a dense flow's step.
        double* __restrict hi = sc.reach_hi.data();
        std::uint32_t* __restrict picked = sc.picked.data();
        const std::size_t width = last - first;
        const std::uint32_t* __restrict place_order = order + first;
        const double* __restrict place_key = keys + first;
        const double reach_c = chord_reach;
#pragma omp simd
        for (std::size_t c = 0; c < width; ++c)
            hi[c] = reach_ahead(place_key[c], xe[place_order[c]], reach_c);
        // The pick reads two arrays in order; resting particles, which sweep no
        // one (and are skipped as partners), are left out after it: they are few.
        std::size_t count = 0;
        const std::size_t inner = std::min(last, s.size() - 1);
        const double* __restrict next_key = keys + 1;
        for (std::size_t k = first; k < inner; ++k) {
            picked[count] = std::uint32_t(k);
            count += next_key[k] <= hi[k - first];
        }
        // The last place: its next is an image.
        for (std::size_t k = inner; k < last; ++k) {
            picked[count] = std::uint32_t(k);
            count += broad_.next_key(k) <= hi[k - first];
        }
        if (4 * count < width || !sweep_by_offset_) {
            for (std::size_t c = 0; c < count; ++c)
                if (!resting[order[picked[c]]])
                    broad_.sweep_from(picked[c], hi[picked[c] - first], pair);
            return overlap();
        }
        const std::size_t swept = sweep_by_offset(s, first, width, sc, found, closest, pair);
        // The last places of the order: their partners may be images.
        for (std::size_t k = first + swept; k < last; ++k)
            if (broad_.next_key(k) <= hi[k - first] && !resting[order[k]])
                broad_.sweep_from(k, hi[k - first], pair);
        return overlap();
    }
    const double reach = d + excursion;
    broad_.sweep_pairs(
        first, last, window,
        [&](std::size_t k) {
            const std::uint32_t i = order[k];
            return s.resting[i] ? -inf : hull_hi(s, i) + reach;
        },
        [&](std::size_t k, std::size_t m, double shift) {
            // Dense timing: every path is a record, none a chord.
            const std::uint32_t i = order[k], j = order[m];
            visit(k, m, shift, hull_lo(s, i), hull_hi(s, i), hull_lo(s, j), hull_hi(s, j), false);
        });
    return overlap();
}

void ContactScheduler::collect_candidates(Lane& L) {
    // Straight from the threads' lists, on the lane's own thread: no serial merge, and
    // the lane's pool is written by the thread that reads it. (The lane is empty: every
    // lane is cleared at the start of the step, and again when undone.)
    const bool split = active_lanes_ > 1;
    for (const std::vector<Candidate>& found : found_)
        for (std::size_t k = 0; k < found.size(); ++k) {
            const Candidate& c = found[k];
            if (split && k + 2 * kPrefetchAhead < found.size()) {
                // A lane asks each candidate's place: scattered reads, 18 ns each unasked.
                broad_.prefetch_place(found[k + 2 * kPrefetchAhead].i);
                broad_.prefetch_place(found[k + 2 * kPrefetchAhead].j);
            }
            if (split && !in_lane(L, broad_.place(c.i))) continue;
            if (split && c.j != c.i && !in_lane(L, broad_.place(c.j))) L.conflict = true;
            L.initial.push_back(key_of(c, std::uint32_t(L.pool.size())));
            L.pool.push_back(c);
        }
}

void ContactScheduler::Lane::sort_initial() {
    // (r, kind, numbers) is a total order, so the result does not depend on the merge order.
    sort_by_fraction(
        initial, sorted, bucket_start, [](const HeapKey& k) { return k.r; },
        [](const HeapKey& a, const HeapKey& b) { return b > a; });
}

bool ContactScheduler::gap_before(const ParticleArrays& s, std::size_t place, double reach) const {
    // No particle before `place` (in the sweep's direction, images included) reaches it:
    // the test of the sweep's first pass, for every place within one window before it.
    const std::uint32_t* order = broad_.order().data();
    const double* keys = broad_.keys().data();
    const double window = reach + max_excursion_;
    bool gap = false;  // the walk ends without a verdict: every other place is in the window
    const bool domain_end = broad_.scan_back(place, [&](std::size_t m, double offset) {
        if (keys[m] + offset < keys[place] - window) return !(gap = true);
        const std::uint32_t i = order[m];
        return s.resting[i] || reach_ahead(keys[m], s.x_end[i], reach) + offset < keys[place];
    });
    return domain_end || gap;
}

bool ContactScheduler::split_lanes(const ParticleArrays& s, std::size_t count) {
    const std::size_t n = broad_.size();
    const double reach = physics_.d + max_excursion_;
    if (broad_.sweeps_all(2.0 * (reach + max_excursion_) * double(count))) return false;
    // Cuts near equal shares of the sorted order, each moved forward to the first gap.
    std::size_t cuts[64];
    for (std::size_t l = 0; l < count; ++l) {
        std::size_t place = l * n / count, tries = 0;
        while (!gap_before(s, place, reach)) {
            if (++tries > n / (4 * count)) return false;  // no gap in a quarter share
            place = (place + 1) % n;
        }
        cuts[l] = place;
        if (l > 0 && cuts[l] <= cuts[l - 1]) return false;
    }
    for (std::size_t l = 0; l < count; ++l) {
        lanes_[l].first_place = std::uint32_t(cuts[l]);
        lanes_[l].last_place = std::uint32_t(cuts[(l + 1) % count]);
    }
    return true;
}

bool ContactScheduler::lanes_stayed_apart(const ParticleArrays& s) const {
    double excursion = max_excursion_;
    std::uint32_t cuts[64];
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        excursion = std::max(excursion, lanes_[l].max_excursion);
        cuts[l] = lanes_[l].first_place;
    }
    return stayed_apart(s, cuts, active_lanes_, excursion);
}

bool ContactScheduler::stayed_apart(const ParticleArrays& s, const std::uint32_t* cuts,
                                    std::size_t count, double excursion) const {
    // Across every cut, the paths swept this step on either side stay d apart: then no
    // contact joined two lanes, and one lane would have found exactly the same contacts.
    const std::uint32_t* order = broad_.order().data();
    const double* keys = broad_.keys().data();
    const double d = physics_.d, span = 2.0 * excursion + d;
    for (std::size_t l = 0; l < count; ++l) {
        const std::size_t cut = cuts[l];
        // The highest reach of the paths before the cut, the lowest after it.
        double before = -std::numeric_limits<double>::infinity();
        double after = std::numeric_limits<double>::infinity();
        broad_.scan_back(cut, [&](std::size_t m, double offset) {
            if (keys[m] + offset < keys[cut] - span) return false;
            before = std::max(before, hull_hi(s, order[m]) + offset);
            return true;
        });
        broad_.scan_from(cut, [&](std::size_t m, double offset) {
            if (keys[m] + offset > keys[cut] + span) return false;
            after = std::min(after, hull_lo(s, order[m]) + offset);
            return true;
        });
        if (!(before + d < after)) return false;
    }
    return true;
}

namespace {
constexpr std::uint32_t kNoCandidate = ~std::uint32_t(0);
// The tiles' bound on this step's excursions in x, over the last step's: the velocities
// change little in a step, and a bound passed only costs a step run again after the pass.
constexpr double kTileBoundMargin = 1.5;
}  // namespace

bool ContactScheduler::cut_tiles(const ParticleArrays& s) {
    const std::size_t n = s.size(), threads = std::size_t(max_threads());
    if (!fusion_enabled_ || n < fuse_min_ || !pairs_on_ || dense_mode_ || broad_.all_pairs() ||
        broad_.size() != n || !(last_pass_excursion_ > 0.0) || threads > 32 ||
        n < kParallelMin)  // (below it the pass is not split into threads' parts)
        return false;
    Tiles& T = tiles_;
    T.bound = kTileBoundMargin * last_pass_excursion_;
    // A cut is a gap in the start x wider than d and two excursions: no chord reaches
    // across it, and no pair is swept across it (the pass checks the bound).
    const double gap = physics_.d + 2.0 * T.bound;
    if (broad_.sweeps_all(gap)) return false;
    const double* keys = broad_.keys().data();
    const double before_first = periodic_.enabled ? keys[n - 1] - periodic_.length
                                                  : -std::numeric_limits<double>::infinity();
    const std::size_t count = std::max<std::size_t>(2, n / tile_places_);
    T.cuts.clear();
    for (std::size_t t = 0; t < count; ++t) {
        std::size_t place = t * n / count;
        const std::size_t end = std::min(n, place + n / (4 * count) + 1);
        while (place < end && !(keys[place] - (place > 0 ? keys[place - 1] : before_first) > gap))
            ++place;
        if (place == end || (t > 0 && place <= T.cuts.back())) return false;
        T.cuts.push_back(std::uint32_t(place));
    }
    // Each tile's slots, taken over the whole chunks of places it overlaps (the broad
    // phase keeps them). The storage is sorted into this order every few steps, so a
    // tile's slots are nearly its places.
    const auto slots = [&](std::size_t first, std::size_t last, std::uint32_t& lo,
                           std::uint32_t& hi) {
        if (first < last)
            for (std::size_t c = first / kChunk; c <= (last - 1) / kChunk; ++c) {
                lo = std::min(lo, broad_.slots_begin(c));
                hi = std::max(hi, broad_.slots_end(c));
            }
    };
    T.begin.assign(count, ~std::uint32_t(0));
    T.ready.assign(count, 0);
    for (std::size_t t = 0; t + 1 < count; ++t)
        slots(T.cuts[t], T.cuts[t + 1], T.begin[t], T.ready[t]);
    slots(T.cuts[count - 1], n, T.begin[count - 1], T.ready[count - 1]);
    slots(0, T.cuts[0], T.begin[count - 1], T.ready[count - 1]);
    // Whose each tile is: the thread whose part of the pass (max_over_chunks's) holds all
    // its slots, else none (`threads`: a seam tile).
    T.owner.resize(count);
    for (std::size_t t = 0; t < count; ++t) {
        T.owner[t] = std::uint32_t(threads);
        for (std::size_t k = 0; k < threads; ++k)
            if (T.begin[t] >= first_chunk(k, threads, n) * kChunk &&
                T.ready[t] <= std::min(n, first_chunk(k + 1, threads, n) * kChunk))
                T.owner[t] = std::uint32_t(k);
    }
    // By owner, then readiness (the seam tiles last).
    T.run_order.resize(count);
    for (std::size_t t = 0; t < count; ++t) T.run_order[t] = std::uint32_t(t);
    std::sort(T.run_order.begin(), T.run_order.end(), [&](std::uint32_t a, std::uint32_t b) {
        if (T.owner[a] != T.owner[b]) return T.owner[a] < T.owner[b];
        return T.ready[a] < T.ready[b] || (T.ready[a] == T.ready[b] && a < b);
    });
    T.group.assign(threads + 1, count);  // group[k]: the first of owner k's tiles
    for (std::size_t k = count; k-- > 0;) T.group[T.owner[T.run_order[k]]] = k;
    for (std::size_t k = threads; k-- > 0;) T.group[k] = std::min(T.group[k], T.group[k + 1]);
    if (T.threads.size() < threads) T.threads.resize(threads);
    for (std::size_t k = 0; k < threads; ++k) {
        Tiles::Thread& own = T.threads[k];
        own.bed_head.assign(count, kNoCandidate);
        own.bed_tail.assign(count, kNoCandidate);
        own.bed_link.clear();
        own.next = T.group[k];
        own.bucketed = 0;
        own.seen = own.seconds = 0.0;
        own.failed = false;
    }
    for (std::size_t k = threads; k < T.threads.size(); ++k) T.threads[k].failed = false;
    active_lanes_ = threads;
    for (std::size_t l = 0; l < threads; ++l) {
        lanes_[l].max_excursion = lanes_[l].max_upstream = T.bound;
        lanes_[l].overlap = 0.0;
        lanes_[l].run_starts.clear();
    }
    undoable_ = true;
    return true;
}

std::size_t ContactScheduler::tile_of(std::uint32_t place) const {
    const std::vector<std::uint32_t>& cuts = tiles_.cuts;
    const auto above =
        std::size_t(std::upper_bound(cuts.begin(), cuts.end(), place) - cuts.begin());
    return above == 0 ? cuts.size() - 1 : above - 1;  // before the first cut: the last tile's
}

double ContactScheduler::fused_seconds() const {
    double longest = 0.0;
    for (const Tiles::Thread& own : tiles_.threads) longest = std::max(longest, own.seconds);
    return longest;
}

void ContactScheduler::after_chunk(ParticleArrays& s, std::size_t last, double excursion) {
    Tiles& T = tiles_;
    if (!T.active) return;
    const auto thread = std::size_t(thread_id());
    Tiles::Thread& own = T.threads[thread];
    if (own.failed) return;
    own.seen = std::max(own.seen, excursion);
    if (own.seen > T.bound) {  // the bound failed: the step's contacts run after the pass
        own.failed = true;
        return;
    }
    // The chunk's bed candidates, each onto its tile's list. They come in slot order, and
    // the slots nearly in the tiles' order: most are in the tile of the one before.
    const std::vector<Candidate>& found = found_[thread];
    const std::size_t count = T.cuts.size();
    own.bed_link.resize(found.size());
    std::size_t t = count - 1;
    for (; own.bucketed < found.size(); ++own.bucketed) {
        const std::uint32_t place = broad_.place(found[own.bucketed].i);
        if (!(t + 1 < count && place >= T.cuts[t] && place < T.cuts[t + 1])) t = tile_of(place);
        const auto k = std::uint32_t(own.bucketed);
        own.bed_link[k] = kNoCandidate;
        (own.bed_head[t] == kNoCandidate ? own.bed_head[t] : own.bed_link[own.bed_tail[t]]) = k;
        own.bed_tail[t] = k;
    }
    const std::size_t end = T.group[thread + 1];
    if (own.next == end || T.ready[T.run_order[own.next]] > last) return;
    const auto t_start = Clock::now();
    Lane& L = lanes_[thread];
    while (own.next < end && T.ready[T.run_order[own.next]] <= last) {
        run_tile(s, T.run_order[own.next++], L, own, scratch_[thread]);
        if (L.conflict) {
            own.failed = true;
            break;
        }
    }
    own.seconds += seconds_since(t_start);
}

void ContactScheduler::run_tile(ParticleArrays& s, std::size_t tile, Lane& L, Tiles::Thread& own,
                                Scratch& scratch) {
    Tiles& T = tiles_;
    const std::size_t count = T.cuts.size(), n = s.size();
    L.first_place = T.cuts[tile];
    L.last_place = T.cuts[(tile + 1) % count];
    L.pool.clear();
    L.initial.clear();
    L.heap.clear();
    L.initial_next = 0;
    // The pass's bed candidates of the tile's particles: one thread's, or on a seam both.
    for (std::size_t k = 0; k < active_lanes_; ++k) {
        const Tiles::Thread& by = T.threads[k];
        const std::vector<Candidate>& bed = found_[k];
        for (std::uint32_t c = by.bed_head[tile]; c != kNoCandidate; c = by.bed_link[c]) {
            L.initial.push_back(key_of(bed[c], std::uint32_t(L.pool.size())));
            L.pool.push_back(bed[c]);
        }
    }
    // The tile's pair candidates: the pass's sweep, over the tile's places only. The pass
    // has not ended, so the excursions' bound bounds the upstream reach too (a bound of
    // its own gained nothing at 10^6).
    own.found.clear();
    const auto sweep = [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; c += kChunk)
            L.overlap = std::max(L.overlap, sweep_places(s, c, std::min(last, c + kChunk), T.bound,
                                                         T.bound, scratch, own.found));
    };
    if (tile + 1 < count) {
        sweep(T.cuts[tile], T.cuts[tile + 1]);
    } else {
        sweep(T.cuts[tile], n);
        sweep(0, T.cuts[0]);
    }
    for (const Candidate& c : own.found) {
        if (!in_lane(L, broad_.place(c.i)) || !in_lane(L, broad_.place(c.j))) {
            L.conflict = true;  // a pair across the cut: the bound was too small
            return;
        }
        L.initial.push_back(key_of(c, std::uint32_t(L.pool.size())));
        L.pool.push_back(c);
    }
    L.sort_initial();
    L.run_starts.push_back(std::uint32_t(L.events.size()));
    const std::size_t first_record = L.touched.size();
    run_lane(L, s);
    // While the tile's particles are in cache (the step's end at 10^6 wrote them back at
    // random from memory). Their records stay, for the check of the cuts.
    if (!L.conflict) write_back_records(L, s, first_record, true);
}

void ContactScheduler::write_back_records(Lane& L, ParticleArrays& s, std::size_t first,
                                          bool keep_records) {
    // Record k is touched[k]'s (touch() appends both). The particles are scattered, in the
    // order of their first contact: their lines are requested a few ahead.
    const std::size_t count = L.touched.size();
    for (std::size_t k = first; k < count; ++k) {
        if (k + kPrefetchAhead < count) {
            const std::uint32_t ahead = L.touched[k + kPrefetchAhead];
            for (const std::vector<double>* a : {&s.x_end, &s.y_end, &s.u_end, &s.v_end})
                prefetch(a->data() + ahead);
            prefetch(&s.resting[ahead]);
            prefetch(&path_of_[ahead]);
        }
        const std::uint32_t i = L.touched[k];
        const Segment& sg = L.paths[k].seg;
        const Vec2 p = sg.position(1.0), vel = sg.velocity(1.0);
        if (keep_records)  // the state replaced, for the undo
            L.saved_end.push_back(EndState{s.x_end[i], s.y_end[i], s.u_end[i], s.v_end[i]});
        else
            path_of_[i] = -1;
        s.x_end[i] = p.x();
        s.y_end[i] = p.y();
        s.u_end[i] = s.resting[i] ? 0.0 : vel.x();
        s.v_end[i] = s.resting[i] ? 0.0 : vel.y();
    }
}

bool ContactScheduler::finish_tiles(ParticleArrays& s, double pass_excursion,
                                    std::vector<Event>& events) {
    Tiles& T = tiles_;
    T.active = false;
    const std::size_t threads = active_lanes_;
    pair_seconds_ += fused_seconds();
    // The seam tiles, in lane 0, now that every particle has moved.
    Tiles::Thread& first = T.threads[0];
    if (!T.failed())
        for (std::size_t k = T.group[threads]; k < T.run_order.size() && !first.failed; ++k) {
            run_tile(s, T.run_order[k], lanes_[0], first, scratch_[0]);
            first.failed = lanes_[0].conflict;
        }
    bool apart = !T.failed() && pass_excursion <= T.bound && !force_lane_fallback_;
    double excursion = pass_excursion;
    for (std::size_t l = 0; l < threads; ++l) {
        apart = apart && T.threads[l].next == T.group[l + 1];
        excursion = std::max(excursion, lanes_[l].max_excursion);
    }
    apart = apart && stayed_apart(s, T.cuts.data(), T.cuts.size(), excursion);
    if (!apart) {
        ++fused_fallbacks_;
        undo_lanes(s);
        active_lanes_ = 1;
        undoable_ = false;
        return false;
    }
    ++fused_steps_;
    written_back_ = true;
    // The one lane's order is the tiles' runs of events merged by their heads' keys, as
    // the lanes' are. A run is not always sorted (a contact found after another can be
    // at the same r with a smaller key): merged by their heads, the runs give the order
    // of their running maxima, so each event is sorted by its run's largest key so far,
    // and then by its lane and place in the lane. (A merge through a heap cost 2.5 % of
    // the step at 10^6: its branches are coin tosses.)
    std::vector<HeapKey>& keys = lanes_[0].initial;  // the tiles' scratch, free now
    keys.clear();
    for (std::size_t l = 0; l < threads; ++l) {
        Lane& L = lanes_[l];
        counters_.max_overlap = std::max(counters_.max_overlap, L.overlap);
        L.run_starts.push_back(std::uint32_t(L.events.size()));
        for (std::size_t r = 0; r + 1 < L.run_starts.size(); ++r)
            for (std::size_t k = L.run_starts[r]; k < L.run_starts[r + 1]; ++k) {
                const HeapKey& key = L.event_keys[k];
                keys.push_back(k == L.run_starts[r] || key > keys.back() ? key : keys.back());
                keys.back().slot = std::uint32_t(l << kLaneShift | k);
            }
    }
    sort_by_fraction(
        keys, lanes_[0].sorted, lanes_[0].bucket_start, [](const HeapKey& k) { return k.r; },
        [](const HeapKey& a, const HeapKey& b) { return b > a || (!(a > b) && a.slot < b.slot); });
    const auto event = [&](std::uint32_t slot) -> const Event& {
        return lanes_[slot >> kLaneShift].events[slot & std::uint32_t(kIndexMask)];
    };
    // The events left the cache during the pass: each is requested a few ahead.
    constexpr std::size_t ahead = 8;
    for (std::size_t k = 0; k < keys.size(); ++k) {
        if (k + ahead < keys.size()) {
            const auto* e = reinterpret_cast<const char*>(&event(keys[k + ahead].slot));
            prefetch(e);
            prefetch(e + sizeof(Event) - 1);
        }
        events.push_back(event(keys[k].slot));
    }
    undoable_ = false;
    return true;
}

void ContactScheduler::undo_lanes(ParticleArrays& s) {
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        Lane& L = lanes_[l];
        for (const Saved& v : L.saved) {
            s.resting[v.i] = v.resting;
            s.patch_active[v.i] = v.patch_active;
            s.contact[v.i] = v.contact;
        }
        for (std::size_t k = 0; k < L.saved_end.size(); ++k) {
            const std::uint32_t i = L.touched[k];
            const EndState& e = L.saved_end[k];
            s.x_end[i] = e.x, s.y_end[i] = e.y, s.u_end[i] = e.u, s.v_end[i] = e.v;
        }
        for (std::uint32_t i : L.touched) path_of_[i] = -1;
        L.clear();
    }
}

std::uint64_t ContactScheduler::contact_budget(std::size_t n) const {
    return std::uint64_t(scene_.numerics.max_contacts_per_particle) *
           std::uint64_t(std::max<std::size_t>(n, 1));
}

void ContactScheduler::check_contact_budget(std::uint64_t processed, std::size_t n) const {
    const std::uint64_t budget = contact_budget(n);
    if (processed > budget)
        throw std::runtime_error(fmt::format(
            "more than {} contacts in the step at t = {:.6g} s ({} per particle); reduce "
            "numerics.dt or raise numerics.max_contacts_per_particle",
            budget, t0_, scene_.numerics.max_contacts_per_particle));
}

void ContactScheduler::prefetch_neighbours(const ParticleArrays& s, std::uint32_t i) const {
    // The fields that the pair test after a contact reads first (schedule_pair) of the
    // particles on either side of i in x: the nearest that for_each_near finds.
    const std::size_t n = broad_.size();
    if (i >= n || n < 2) return;
    const std::size_t k = broad_.place(i);
    for (const std::size_t m : {k == 0 ? n - 1 : k - 1, k + 1 == n ? 0 : k + 1}) {
        const std::uint32_t j = broad_.order()[m];
        prefetch(&s.x[j]);
        prefetch(&s.x_end[j]);
        prefetch(&s.y_end[j]);
        prefetch(&s.resting[j]);
        prefetch(&path_of_[j]);
    }
}

void ContactScheduler::run_lane(Lane& L, ParticleArrays& s) {
    const std::uint64_t budget = contact_budget(s.size());
    HeapKey key;
    while (L.pop(key)) {
        // A contact reads a dozen arrays of each particle at random places: start loading
        // those of a contact a few ahead (at N = 1e6 the arrays are far out of cache).
        // Two stages: far ahead the particle's own fields and its sorted place, nearer
        // the neighbourhood there (whose address needs the place).
        if (L.initial_next + 2 * kPrefetchAhead < L.initial.size()) {
            const HeapKey& ahead = L.initial[L.initial_next + 2 * kPrefetchAhead];
            prefetch_particle(s, ahead.i);
            prefetch(&path_of_[ahead.i]);
            prefetch(&L.pool[ahead.slot]);
            broad_.prefetch_place(ahead.i);
            if (ahead.j != ahead.i) {
                prefetch_particle(s, ahead.j);
                prefetch(&path_of_[ahead.j]);
            }
        }
        if (L.initial_next + kPrefetchAhead < L.initial.size())
            broad_.prefetch_near(L.initial[L.initial_next + kPrefetchAhead].i);
        if (pairs_on_ && L.initial_next + kPrefetchAhead / 2 < L.initial.size())
            prefetch_neighbours(s, L.initial[L.initial_next + kPrefetchAhead / 2].i);
        const Candidate c = L.pool[key.slot];

        if (c.version_i != version(c.i) || c.version_j != version(c.j)) continue;  // stale
        if (c.kind == 0) {
            apply_bed(L, s, c, key);
        } else {
            if (s.resting[c.i] || s.resting[c.j]) continue;
            apply_pair(L, s, c, key);
        }
        // The whole step's budget: lanes add theirs up after the merge (resolve).
        if (++L.processed > budget) check_contact_budget(L.processed, s.size());
        // Excursions only grow within a step, so earlier queries stay valid.
        for (std::uint32_t k : {c.i, c.j}) {
            const double behind = s.x[k] - hull_lo(s, k);
            L.max_upstream = std::max(L.max_upstream, behind);
            L.max_excursion = std::max({L.max_excursion, behind, hull_hi(s, k) - s.x[k]});
        }
        schedule_particle(L, s, c.i);
        if (c.j != c.i) schedule_particle(L, s, c.j);
        if (L.conflict) return;  // the step runs again as one lane
    }
}

void ContactScheduler::finish_step(ParticleArrays& s) {
    if (!written_back_) {  // (fused tiles wrote theirs in the pass)
        if (active_lanes_ == 1) {
            // No parallel region, not even with an `if` clause: a team of one still costs
            // microseconds, which the table-1 group run (8 particles) paid at every step.
            write_back_records(lanes_[0], s, 0, false);
        } else {
            // Each lane's particles are its own: each lane's thread writes them back.
#pragma omp parallel for schedule(static, 1) num_threads(int(active_lanes_))
            for (std::ptrdiff_t l = 0; l < std::ptrdiff_t(active_lanes_); ++l)
                write_back_records(lanes_[std::size_t(l)], s, 0, false);
        }
    }
    // Untouched particles end where the integrator put them: take the end arrays whole.
    std::swap(s.x, s.x_end);
    std::swap(s.y, s.y_end);
    std::swap(s.u, s.u_end);
    std::swap(s.v, s.v_end);
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        Lane& L = lanes_[l];
        if (written_back_)
            for (const std::uint32_t i : L.touched) path_of_[i] = -1;
        L.touched.clear();
        L.paths.clear();
    }
    written_back_ = false;
}

void ContactScheduler::leave_patches(ParticleArrays& s, std::size_t first, std::size_t last) const {
    const double level = bed_.contact_level;
    const double* __restrict y = s.y.data();
    std::uint8_t* __restrict active = s.patch_active.data();
    for (std::size_t i = first; i < last; ++i) active[i] = y[i] > level ? 0 : active[i];
}

namespace {
void add_counters(ContactCounters& into, const ContactCounters& d) {
    into.bed_impacts += d.bed_impacts;
    into.particle_collisions += d.particle_collisions;
    into.stops += d.stops;
    into.elastic_fallbacks += d.elastic_fallbacks;
    into.pinned += d.pinned;
    into.energy_gains += d.energy_gains;
    into.max_momentum_error = std::max(into.max_momentum_error, d.max_momentum_error);
    into.max_relative_energy_gain =
        std::max(into.max_relative_energy_gain, d.max_relative_energy_gain);
}
}  // namespace

void ContactScheduler::clear_step(std::size_t n) {
    if (path_of_.size() != n) path_of_.assign(n, -1);
    undoable_ = written_back_ = false;
    tiles_.active = false;
    const auto threads = std::size_t(max_threads());
    if (found_.size() < threads) found_.resize(threads);
    if (scratch_.size() < threads) {
        scratch_.resize(threads);
        for (Scratch& sc : scratch_) sc.size_for_chunks();
    }
    if (lanes_.size() < threads) lanes_.resize(threads);
    active_lanes_ = 1;
    for (Lane& L : lanes_) L.clear();
    for (std::vector<Candidate>& found : found_) found.clear();
    for (Scratch& sc : scratch_) sc.upstream = 0.0;
    pieces_.clear();
}

void ContactScheduler::run_contacts(ParticleArrays& s, std::vector<Event>& events) {
    const std::size_t n = s.size();
    const auto threads = std::size_t(max_threads());
    find_pair_candidates(s);

    // Lanes: with threads, a large system, chord paths (paper and ordered timing; dense
    // paths are all records of lane 0) and a broad phase to cut along.
    const bool lanes = threads > 1 && n >= kParallelMin && !dense_mode_ && pairs_on_ &&
                       threads <= 32 && split_lanes(s, threads);
    active_lanes_ = lanes ? threads : 1;
    undoable_ = lanes;
    // Chords reach upstream at most as far as the pass's did; dense timing's records as far
    // as their excursion.
    const double upstream = dense_mode_ ? max_excursion_ : pass_upstream();
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        lanes_[l].max_excursion = max_excursion_;
        lanes_[l].max_upstream = upstream;
    }
    bool fallback = false;
    if (lanes) {
        ++lane_steps_;
        std::exception_ptr error;
        bool conflict = false;
#pragma omp parallel for schedule(static, 1) num_threads(int(active_lanes_)) reduction(|| \
                                                                                       : conflict)
        for (std::ptrdiff_t l = 0; l < std::ptrdiff_t(active_lanes_); ++l) {
            Lane& L = lanes_[std::size_t(l)];
            try {
                collect_candidates(L);
                L.sort_initial();
                if (!L.conflict) run_lane(L, s);
            } catch (...) {
#pragma omp critical(bedload_lane_error)
                if (!error) error = std::current_exception();
                L.conflict = true;
            }
            conflict = conflict || L.conflict;
        }
        if (error) std::rethrow_exception(error);
        fallback = conflict || force_lane_fallback_ || !lanes_stayed_apart(s);
        if (fallback) {
            ++lane_fallbacks_;
            undo_lanes(s);
            active_lanes_ = 1;
            undoable_ = false;
            lanes_[0].max_excursion = max_excursion_;
            lanes_[0].max_upstream = upstream;
        }
    }
    if (!lanes || fallback) {
        collect_candidates(lanes_[0]);
        lanes_[0].sort_initial();
        run_lane(lanes_[0], s);
    }

    // The lanes' events in the one order of (r, kind, numbers), as one lane gives them.
    std::size_t heads[64] = {};
    for (;;) {
        std::size_t best = active_lanes_;
        for (std::size_t l = 0; l < active_lanes_; ++l) {
            const Lane& L = lanes_[l];
            if (heads[l] == L.events.size()) continue;
            if (best == active_lanes_ ||
                lanes_[best].event_keys[heads[best]] > L.event_keys[heads[l]])
                best = l;
        }
        if (best == active_lanes_) break;
        events.push_back(lanes_[best].events[heads[best]++]);
    }
}

void ContactScheduler::resolve(ParticleArrays& s, double t, double dt, double max_excursion,
                               std::vector<Event>& events) {
    const std::size_t n = s.size();
    auto t_start = Clock::now();
    t0_ = t;
    dt_ = dt;
    max_excursion_ = max_excursion;
    if (dense_mode_) {
        // The integrated path through both ends: the dense timing of spec 1.4.
        for (std::uint32_t i = 0; i < n; ++i) {
            if (s.resting[i]) continue;
            const Vec2 p0(s.x[i], s.y[i]), p1(s.x_end[i], s.y_end[i]);
            const Vec2 v0(s.u[i], s.v[i]), v1(s.u_end[i], s.v_end[i]);
            if (dynamics_->dense_path) {
                // rk45: the step integrated again, keeping its continuous extension.
                const Segment seg = restart(s, i, 0.0, p0, v0);
                Path& p = touch(lanes_[0], s, i);
                p.seg = seg;
                const Extent box = extent(p.seg, 0.0);
                p.lo = box.x_lo;
                p.hi = box.x_hi;
                continue;
            }
            Vec2 a0, a1;
            dynamics_->acceleration(physics_, s, i, p0.y(), v0.x(), v0.y(), a0.x(), a0.y());
            dynamics_->acceleration(physics_, s, i, p1.y(), v1.x(), v1.y(), a1.x(), a1.y());
            Path& p = touch(lanes_[0], s, i);
            p.seg = Segment::hermite(0.0, p0, v0, a0, p1, v1, a1, dt);
            const Extent box = extent(p.seg, 0.0);
            p.lo = box.x_lo;
            p.hi = box.x_hi;
        }
    }
    if (dense_mode_) {
        prepare_dense(s);
        bed_seconds_ += seconds_since(t_start);
        t_start = Clock::now();  // (the other timings' bed work is in Engine::integrate)
    }
    // The contacts ran fused into the pass (tiles), or run now, in lanes or as one.
    last_pass_excursion_ = max_excursion;
    if (!(tiles_.active && finish_tiles(s, max_excursion, events))) run_contacts(s, events);
    std::uint64_t processed = 0;
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        add_counters(counters_, lanes_[l].counters);
        processed += lanes_[l].processed;
        max_excursion_ = std::max(max_excursion_, lanes_[l].max_excursion);
    }
    // Lanes found the one lane's contacts, so their sum is its count: the step fails on
    // any thread count, or on none.
    check_contact_budget(processed, n);
    counters_.max_events_in_step = std::max(counters_.max_events_in_step, processed);
    (pairs_on_ ? pair_seconds_ : bed_seconds_) += seconds_since(t_start);
    finish_step(s);
}

}  // namespace bedload
