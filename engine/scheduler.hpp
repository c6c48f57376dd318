// The contact scheduler: after the integrator has moved every particle along its
// chord, bed contacts (eq. 4) and pair collisions (eq. 10) are processed in the
// order of their step fraction r_c, as spec 1.4 defines for each timing mode:
//  - paper:   pairs that overlap at the end of the step (eq. 5), each at most once a step;
//  - ordered: every contact along the chords, several per particle, with a bounded budget.
// How particles move between contacts is in segment.hpp, what a contact does in
// bed_rebound.hpp and collisions.hpp, and who can touch whom in broad_phase.hpp.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/bed_rebound.hpp"
#include "engine/boundaries.hpp"
#include "engine/broad_phase.hpp"
#include "engine/collisions.hpp"
#include "engine/events.hpp"
#include "engine/integrator.hpp"
#include "engine/physics.hpp"
#include "engine/state.hpp"

namespace bedload {

struct ContactCounters {
    std::uint64_t bed_impacts = 0, particle_collisions = 0, stops = 0, relaunches = 0;
    std::uint64_t elastic_fallbacks = 0, relaunch_waits = 0, pinned = 0;
    std::uint64_t energy_gains = 0;   // collisions whose kinetic energy rose beyond rounding
    double max_overlap = 0.0;         // [m], measured at the start of every step
    double max_momentum_error = 0.0;  // max |d(p1+p2)| / (|p1| + |p2|)
    double max_relative_energy_gain = 0.0;
    std::uint64_t max_events_in_step = 0;
};

class ContactScheduler {
  public:
    ContactScheduler(const Scene& scene, const Physics& physics, const Derived& derived,
                     StreamDomain stream_domain, bool all_pairs_broad_phase = false);

    void set_periodic(const PeriodicX& periodic) { periodic_ = periodic; }
    // Sizes the working arrays for n particles up front, generously (untouched capacity
    // costs address space, not memory), so that steps do not allocate.
    void reserve(std::size_t n);
    // The integrator, needed by dense timing to integrate the motion after a contact.
    void set_dynamics(const Dynamics& dynamics) { dynamics_ = &dynamics; }

    // Start of a step: relaunches resting particles (spec 1.6 step 5) and measures the
    // overlap left by the previous step.
    void begin_step(ParticleArrays& s, double t, std::vector<Event>& events);

    // Resolves the contacts of the step [t, t + dt] and writes the final state into
    // (x, y, u, v); x is left unwrapped for the boundary stage.
    void resolve(ParticleArrays& s, double t, double dt, std::vector<Event>& events);

    const ContactCounters& counters() const { return counters_; }
    // Wall time spent on bed contacts and on pair contacts (broad phase included).
    double bed_seconds() const { return bed_seconds_; }
    double pair_seconds() const { return pair_seconds_; }
    ContactCounters& counters() { return counters_; }

  private:
    struct Candidate {
        double r;
        std::uint8_t kind;  // 0 bed, 1 pair
        std::uint32_t i, j;
        std::uint32_t version_i, version_j;
        BedContact bed;
        bool operator>(const Candidate& o) const {
            if (r != o.r) return r > o.r;
            if (kind != o.kind) return kind > o.kind;
            if (i != o.i) return i > o.i;
            return j > o.j;
        }
    };
    // The path of a particle whose motion this step is no longer its chord (after a
    // contact, or always in dense timing). Untouched particles have no record: their
    // path is the chord between the state arrays' start and end, built on demand.
    struct Path {
        Segment seg;
        double lo, hi;              // x hull of everything swept this step
        std::uint32_t version = 0;  // bumped at every contact, to drop stale candidates
        std::uint32_t bed_contacts = 0;
    };

    Segment chord(const ParticleArrays& s, std::uint32_t i) const;
    Segment path(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? chord(s, i) : paths_[std::size_t(p)].seg;
    }
    std::uint32_t version(std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? 0u : paths_[std::size_t(p)].version;
    }
    double hull_lo(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? std::min(s.x[i], s.x_end[i]) : paths_[std::size_t(p)].lo;
    }
    double hull_hi(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? std::max(s.x[i], s.x_end[i]) : paths_[std::size_t(p)].hi;
    }
    // The record of particle i, created from its chord on first use.
    std::size_t touch(const ParticleArrays& s, std::uint32_t i);
    // Replaces particle i's path from fraction r on; grows its hull and bumps its version.
    void replace_path(ParticleArrays& s, std::uint32_t i, const Segment& seg);

    void schedule_particle(ParticleArrays& s, std::uint32_t i);
    void schedule_bed(ParticleArrays& s, std::uint32_t i, std::vector<Candidate>& out);
    void schedule_pair(const ParticleArrays& s, std::uint32_t i, std::uint32_t j,
                       std::vector<Candidate>& out) const;
    void push(const Candidate& c);
    // The path after a contact at fraction r: straight, or integrated in dense timing.
    Segment restart(const ParticleArrays& s, std::uint32_t i, double r, const Vec2& p,
                    const Vec2& vel);
    void apply_bed(ParticleArrays& s, const Candidate& c, std::vector<Event>& events);
    void apply_pair(ParticleArrays& s, const Candidate& c, std::vector<Event>& events);
    // Candidates found in parallel, merged into the heap (whose order is total, so the
    // result does not depend on the thread split).
    void prepare(ParticleArrays& s);
    void find_pair_candidates(const ParticleArrays& s);
    void merge_candidates();
    void finish_step(ParticleArrays& s);
    Stream stream(ParticleArrays& s, std::uint32_t i) {
        return Stream{seed_, domain_, s.id[i], &s.draws[i]};
    }

    const Scene& scene_;
    Physics physics_;
    BedParams bed_;
    CollisionParams pair_;
    StreamDomain domain_;
    std::uint64_t seed_;
    PeriodicX periodic_;
    BroadPhase broad_;
    bool bed_on_, pairs_on_, paper_mode_, dense_mode_;
    const Dynamics* dynamics_ = nullptr;
    double t0_ = 0, dt_ = 0;

    // Per-step working arrays; their capacity is kept, so a step allocates nothing.
    std::vector<std::int32_t> path_of_;  // index into paths_, or -1: the chord
    std::vector<Path> paths_;
    std::vector<std::uint32_t> touched_;  // particles with a record, in creation order
    std::vector<Rk45Piece> pieces_;       // dense timing with rk45: the paths' substeps
    double max_excursion_ = 0.0;
    // The candidates of the step, in the order (r, kind, i, j) through small keys: those
    // found before any contact sorted once (so the next ones are known and their particles
    // prefetched), those found after a contact in a min-heap; the next contact is the
    // smaller of the two heads.
    struct HeapKey {
        double r;
        std::uint32_t i, j;
        std::uint32_t slot;  // index into pool_
        std::uint8_t kind;
        bool operator>(const HeapKey& o) const {
            if (r != o.r) return r > o.r;
            if (kind != o.kind) return kind > o.kind;
            if (i != o.i) return i > o.i;
            return j > o.j;
        }
    };
    std::vector<Candidate> pool_;
    std::vector<HeapKey> initial_;
    std::size_t initial_next_ = 0;
    std::vector<HeapKey> heap_;
    bool pop(HeapKey& next);  // the next candidate, false when none is left
    std::vector<std::vector<Candidate>> found_;  // per thread, before the merge
    // Per thread, one chunk of places or particles: the sweep's reach and the places (or
    // particles) that a branch-free first pass picked out for the scalar work.
    struct Scratch {
        std::vector<double> reach_hi;
        std::vector<std::uint32_t> picked;
    };
    std::vector<Scratch> scratch_;
    std::vector<std::uint64_t> paper_done_;      // sorted pair keys collided this step
    ContactCounters counters_;
    double bed_seconds_ = 0, pair_seconds_ = 0;
};

}  // namespace bedload
