// The contact scheduler: after the integrator has moved every particle along its
// chord, bed contacts (eq. 4) and pair collisions (eq. 10) are processed in the
// order of their step fraction r_c, as spec 1.4 defines for each timing mode:
//  - paper:   pairs that overlap at the end of the step (eq. 5), each at most once a step;
//  - ordered: every contact along the chords, several per particle, with a bounded budget.
// How particles move between contacts is in segment.hpp, what a contact does in
// bed_rebound.hpp and collisions.hpp, and who can touch whom in broad_phase.hpp.
// Where the contacts run is an optimisation that never changes a bit: after the whole
// pass as one lane, in lanes on several threads, or at large N in tiles fused into the
// integrator's pass (after_chunk).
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
#include "engine/pair_set.hpp"
#include "core/physics.hpp"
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

    // Start of a step [t, t + dt]: empties the step's working sets, sorts the broad phase,
    // relaunches resting particles (spec 1.6 step 5) and, at large N, cuts the sorted order
    // into tiles whose contacts run during the integrator's pass.
    void begin_step(ParticleArrays& s, double t, double dt, std::vector<Event>& events);

    // After the integrator, for the particles [first, last) (the engine's pass over each
    // chunk while it is in cache): finds the bed contacts of those whose chord comes down
    // to the bed, and returns their largest excursion in x (and keeps, per thread, the
    // farthest a chord goes upstream, for the pair sweep). Nothing in dense timing, whose
    // paths resolve() builds first.
    double find_bed_candidates(ParticleArrays& s, std::size_t first, std::size_t last);

    // Tile fusion (N >= kFuseMin): each tile's contacts run as soon as the integrator's
    // pass has moved all of the tile's particles, while their lines are still in cache,
    // instead of after the whole pass in time order across the domain (at 10^6 a
    // contact's two dozen lines were each a miss to memory). The tiles are lanes, run one
    // after another in each thread's part of the pass: resolve() checks that they stayed
    // apart, as it checks the lanes, and undoes them and runs the step's contacts after the
    // pass if not. Bitwise the same either way, on any thread count.
    bool fusing() const { return tiles_.active && !tiles_.failed(); }
    // After the calling thread's pass over the chunk ending at slot `last`, whose largest
    // excursion was `excursion`: runs its tiles now ready.
    void after_chunk(ParticleArrays& s, std::size_t last, double excursion);
    // The pass met a non-finite state: the step's contacts run after it, as one lane.
    void abandon_fusion() {
        if (tiles_.active) tiles_.threads[std::size_t(thread_id())].failed = true;
    }
    // The wall time of the tiles in the pass (its slowest thread's), which is not the
    // integrator's.
    double fused_seconds() const;

    // Resolves the contacts of the step [t, t + dt] and writes the final state into
    // (x, y, u, v); x is left unwrapped for the boundary stage. max_excursion: the largest
    // of find_bed_candidates over every chunk.
    void resolve(ParticleArrays& s, double t, double dt, double max_excursion,
                 std::vector<Event>& events);
    // Wall time of the bed contacts spent in the engine's pass (find_bed_candidates).
    void add_bed_seconds(double seconds) { bed_seconds_ += seconds; }

    // A particle above the contact level at the end of the step has left its patch of
    // bed (spec 1.3); for the particles [first, last), in the engine's end-of-step pass.
    void leave_patches(ParticleArrays& s, std::size_t first, std::size_t last) const;

    // The x order of the last step's start, and the storage moved into it.
    const BroadPhase& broad_phase() const { return broad_; }
    void storage_sorted() { broad_.renumber(); }

    const ContactCounters& counters() const { return counters_; }
    // Whether the pair sweep takes its dense chunks by offset (default) or, like its dilute
    // ones, one place at a time: the same pairs either way (Ratios/sweep_by_offset).
    void set_sweep_by_offset(bool on) { sweep_by_offset_ = on; }
    // How many chunks of places the pair sweep took by offset (dense chunks), and how many
    // places it then swept one partner at a time past the vector passes (for the tests).
    std::uint64_t chunks_swept_by_offset() const;
    std::uint64_t places_swept_past_offsets() const;
    // Wall time spent on bed contacts and on pair contacts (broad phase included).
    double bed_seconds() const { return bed_seconds_; }
    double pair_seconds() const { return pair_seconds_; }
    ContactCounters& counters() { return counters_; }
    // Steps whose contacts ran in several lanes at once, and those of them undone and run
    // again as one lane because a lane met another's particle (a diagnostic).
    std::uint64_t lane_steps() const { return lane_steps_; }
    std::uint64_t lane_fallbacks() const { return lane_fallbacks_; }
    // Tests: make every multi-lane step fall back, to check that the undo is exact.
    void force_lane_fallback(bool on) { force_lane_fallback_ = on; }
    // Steps whose contacts ran fused into the pass, and those undone and run again after it.
    std::uint64_t fused_steps() const { return fused_steps_; }
    std::uint64_t fused_fallbacks() const { return fused_fallbacks_; }
    // Tests and benchmarks: tile fusion on or off, and the places a tile aims at.
    void set_fusion(bool on) { fusion_enabled_ = on; }
    void set_tile_places(std::size_t places, std::size_t fuse_min) {
        tile_places_ = places, fuse_min_ = fuse_min;
    }
    // Tiles of 2048 to 16384 places gave Ratios/scaling_1e6_to_1e4 1.33, 1.34, 1.38 and 1.39
    // (2048, 4096, 8192, 16384; 4 to 7 runs each). At 10^5 the step's arrays fit the L3
    // cache and fusion gained nothing (one thread over the bare kernel, 3 alternations:
    // 0.385 fused, 0.396 not).
    static constexpr std::size_t kTilePlaces = 4096;
    static constexpr std::size_t kFuseMin = 262144;

  private:
    // Partners sought by offset in vector passes (sweep_by_offset), at most this many
    // places ahead of each place; farther ones one place at a time.
    static constexpr std::size_t kSweepOffsets = 16;
    // Per thread, one chunk of places or particles: the sweep's reach and the places (or
    // particles) that a branch-free first pass picked out for the scalar work.
    struct Scratch {
        std::vector<double> reach_hi;
        std::vector<std::uint32_t> picked;
        // What a pair test reads of the places [first, first + width + kSweepOffsets), in
        // place order: the vector passes read them without gathers.
        std::vector<double> place_x_end, place_y, place_y_end;
        std::vector<std::uint8_t> place_live, near;
        void size_for_chunks() {
            reach_hi.resize(kChunk);
            picked.resize(kChunk);
            for (auto* a : {&place_x_end, &place_y, &place_y_end})
                a->resize(kChunk + kSweepOffsets);
            place_live.resize(kChunk + kSweepOffsets);
            near.resize(kChunk + 8);  // whole words of flags (sweep_by_offset)
        }
        // The largest x_start - x_end among the chords of this thread's chunks this step:
        // how far upstream a chord may start a partner's range (the sweep's reach).
        double upstream = 0.0;
        std::uint64_t chunks_by_offset = 0, places_past_offsets = 0;  // sweep_by_offset
    };
    struct Candidate {
        double r;
        std::uint8_t kind;                 // 0 bed, 1 pair
        std::uint32_t i, j;                // slots
        std::uint32_t number_i, number_j;  // the particles' numbers (ids): the order of ties
        std::uint32_t version_i, version_j;
        BedContact bed;  // ordered through its HeapKey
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

    // The order (r, kind, number_i, number_j) of candidates, as a small key into a lane's
    // pool. Ties (contacts at the same r, such as overlaps at r = 0) go by the particles'
    // numbers, not their slots, so that a sort of the storage changes nothing.
    struct HeapKey {
        double r;
        std::uint32_t i, j;  // slots, for prefetching
        std::uint32_t number_i, number_j;
        std::uint32_t slot;  // index into the lane's pool
        std::uint8_t kind;
        bool operator>(const HeapKey& o) const {
            if (r != o.r) return r > o.r;
            if (kind != o.kind) return kind > o.kind;
            if (number_i != o.number_i) return number_i > o.number_i;
            return number_j > o.number_j;
        }
    };
    static HeapKey key_of(const Candidate& c, std::uint32_t slot) {
        return HeapKey{c.r, c.i, c.j, c.number_i, c.number_j, slot, c.kind};
    }
    // What particle i was before the contacts of this step changed it (a lane's undo).
    struct Saved {
        std::uint32_t i;
        std::uint8_t resting, patch_active;
        ContactFields contact;
    };
    // The end state that a fused tile's record replaced (write_back_records), for the undo.
    struct EndState {
        double x, y, u, v;
    };
    // The contacts of one stretch of the sorted x order, processed in time order. With
    // several threads the domain is cut into lanes at gaps no contact can cross this step,
    // and the lanes run at once; a lane that meets a particle of another lane flags a
    // conflict, and the step's contacts are then undone and processed again as one lane.
    // Without a conflict the lanes' contacts are those of one lane over the whole domain,
    // and their events are merged back into that one order: the result is bitwise the same
    // on any thread count.
    struct Lane {
        std::vector<Path> paths;
        std::vector<std::uint32_t> touched;  // particles with a record, in creation order
        // Candidates: those found before any contact sorted once (so the next ones are
        // known and their particles prefetched), those found after a contact in a
        // min-heap; the next contact is the smaller of the two heads.
        std::vector<Candidate> pool;
        std::vector<HeapKey> initial, heap;
        std::vector<HeapKey> sorted;            // sort_initial's scratch
        std::vector<std::size_t> bucket_start;  // sort_initial's scratch
        std::size_t initial_next = 0;
        PairSet paper_done;            // the pairs collided this step (paper timing)
        std::vector<Candidate> found;  // scratch of schedule_particle
        std::vector<Event> events;
        std::vector<HeapKey> event_keys;  // the candidate each event came from
        std::vector<Saved> saved;
        std::vector<EndState> saved_end;        // touched[k]'s, for the records written back
        std::vector<std::uint32_t> run_starts;  // tiles: where each tile's events begin
        double overlap = 0.0;                   // tiles: the sweep's largest start overlap
        ContactCounters counters;               // this step's, added to the scheduler's at the end
        double max_excursion = 0.0;  // the largest of its paths' excursions in x, either way
        double max_upstream = 0.0;   // the farthest one of them reaches behind its start x
        std::uint64_t processed = 0;
        std::uint32_t first_place = 0, last_place = 0;  // sorted places [first, last), circular
        bool conflict = false;

        void reserve(std::size_t records, std::size_t contacts);
        void clear();
        void sort_initial();
        void emit(const Event& ev, const HeapKey& from) {  // an event, and its place in order
            events.push_back(ev);
            event_keys.push_back(from);
        }
        bool pop(HeapKey& next);  // the next candidate, false when none is left
    };
    // A record's code in path_of_: its lane above kLaneShift, its index in the lane below.
    static constexpr int kLaneShift = 26;
    static constexpr std::int32_t kIndexMask = (std::int32_t(1) << kLaneShift) - 1;
    const Path& record(std::int32_t code) const {
        return lanes_[std::size_t(code >> kLaneShift)].paths[std::size_t(code & kIndexMask)];
    }

    // Tile fusion's state for the step: tile t is the sorted places [cuts[t], cuts[t + 1])
    // (the last wraps around to cuts[0]), its particles in the slots [begin[t], ready[t]).
    // A tile whose slots lie in one thread's part of the pass is that thread's, and runs in
    // its lane once the thread's pass has reached ready[t]; the others, on the seams
    // between the threads' parts, run in lane 0 after the pass.
    struct Tiles {
        std::vector<std::uint32_t> cuts, begin, ready, owner;
        // Each thread's tiles by readiness, thread after thread, then the seam tiles:
        // thread t's are run_order[group[t], group[t + 1]).
        std::vector<std::uint32_t> run_order;
        std::vector<std::size_t> group;
        struct Thread {
            // Its pass's bed candidates (found_[thread]) listed per tile: heads and links.
            std::vector<std::uint32_t> bed_head, bed_tail, bed_link;
            std::vector<Candidate> found;  // a tile's pair candidates
            std::size_t next = 0, bucketed = 0;
            double seen = 0;     // the largest excursion of its pass so far
            double seconds = 0;  // spent in its tiles
            bool failed = false;
        };
        std::vector<Thread> threads;
        double bound = 0;  // the excursions assumed
        bool active = false;
        bool failed() const {
            for (const Thread& t : threads)
                if (t.failed) return true;
            return false;
        }
    };
    Segment chord(const ParticleArrays& s, std::uint32_t i) const;
    Segment path(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? chord(s, i) : record(p).seg;
    }
    // path(s, i).position(1.0), without building the chord (the same operations: a + b).
    Vec2 end_position(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        if (p >= 0) return record(p).seg.position(1.0);
        return Vec2(s.x[i] + (s.x_end[i] - s.x[i]), s.y[i] + (s.y_end[i] - s.y[i]));
    }
    std::uint32_t version(std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? 0u : record(p).version;
    }
    double hull_lo(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? std::min(s.x[i], s.x_end[i]) : record(p).lo;
    }
    double hull_hi(const ParticleArrays& s, std::uint32_t i) const {
        const std::int32_t p = path_of_[i];
        return p < 0 ? std::max(s.x[i], s.x_end[i]) : record(p).hi;
    }
    // The record of particle i in lane L, created from its chord on first use.
    Path& touch(Lane& L, const ParticleArrays& s, std::uint32_t i);
    // Replaces particle i's path from fraction r on; grows its hull and bumps its version.
    void replace_path(Lane& L, ParticleArrays& s, std::uint32_t i, const Segment& seg);
    void save(Lane& L, const ParticleArrays& s, std::uint32_t i);

    void schedule_particle(Lane& L, ParticleArrays& s, std::uint32_t i);
    void schedule_bed(ParticleArrays& s, std::uint32_t i, std::vector<Candidate>& out);
    void schedule_pair(const ParticleArrays& s, const PairSet& paper_done, std::uint32_t i,
                       std::uint32_t j, std::vector<Candidate>& out) const;
    void push(Lane& L, const Candidate& c);
    // The path after a contact at fraction r: straight, or integrated in dense timing.
    Segment restart(const ParticleArrays& s, std::uint32_t i, double r, const Vec2& p,
                    const Vec2& vel);
    void apply_bed(Lane& L, ParticleArrays& s, const Candidate& c, const HeapKey& key);
    void apply_pair(Lane& L, ParticleArrays& s, const Candidate& c, const HeapKey& key);
    // The contacts of lane L in time order.
    void run_lane(Lane& L, ParticleArrays& s);
    void prefetch_neighbours(const ParticleArrays& s, std::uint32_t i) const;
    // numerics.max_contacts_per_particle times n, for the whole step; throws past it.
    std::uint64_t contact_budget(std::size_t n) const;
    void check_contact_budget(std::uint64_t processed, std::size_t n) const;
    bool in_lane(const Lane& L, std::uint32_t place) const {
        return L.first_place <= L.last_place ? place >= L.first_place && place < L.last_place
                                             : place >= L.first_place || place < L.last_place;
    }
    // Cuts the sorted order into `count` lanes at gaps that no pair spans; false if it
    // cannot find such gaps.
    bool split_lanes(const ParticleArrays& s, std::size_t count);
    bool gap_before(const ParticleArrays& s, std::size_t place, double reach) const;
    // Whether the lanes' final paths stay more than d apart across every cut.
    bool lanes_stayed_apart(const ParticleArrays& s) const;
    bool stayed_apart(const ParticleArrays& s, const std::uint32_t* cuts, std::size_t count,
                      double excursion) const;
    void undo_lanes(ParticleArrays& s);
    // Lane L's candidates found before any contact, from every thread's list.
    void collect_candidates(Lane& L);
    // The working sets of a step emptied, and sized for n particles (begin_step).
    void clear_step(std::size_t n);
    // Dense timing: the bed candidates and the excursion, once the paths are built.
    void prepare_dense(ParticleArrays& s);
    // The pair candidates before any contact: one sweep over the sorted order, in parallel.
    void find_pair_candidates(const ParticleArrays& s);
    // That sweep over the places [first, last) (at most kChunk), for excursions up to
    // `excursion` and chords reaching at most `upstream` behind their start, into
    // `found`; returns the largest overlap at the start.
    double sweep_places(const ParticleArrays& s, std::size_t first, std::size_t last,
                        double excursion, double upstream, Scratch& sc,
                        std::vector<Candidate>& found) const;
    // The dense chunks' pairs of sweep_places, by offset, for the places [first, first +
    // width) whose reach ends at sc.reach_hi[k - first]; `closest` takes the smallest
    // squared gap of an overlapping pair; `pair(k, m, shift)` sweeps a place one partner
    // at a time. Returns how many of the places it swept (all but the last few of the
    // order, whose partners may be images).
    template <class Pair>
    std::size_t sweep_by_offset(const ParticleArrays& s, std::size_t first, std::size_t width,
                                Scratch& sc, std::vector<Candidate>& found, double& closest,
                                Pair&& pair) const;
    // Tile fusion: the tiles cut at begin_step (false: the step is not fused), one tile's
    // contacts, and at resolve() the tiles' events merged into one order.
    bool cut_tiles(const ParticleArrays& s);
    std::size_t tile_of(std::uint32_t place) const;
    void run_tile(ParticleArrays& s, std::size_t tile, Lane& L, Tiles::Thread& own,
                  Scratch& scratch);
    bool finish_tiles(ParticleArrays& s, double pass_excursion, std::vector<Event>& events);
    // The end states of lane L's records from `first` on, written into the end arrays
    // (which finish_step makes the state). A fused tile keeps its records (the cuts are
    // checked on them) and the states they replaced (for the undo); the step's end drops
    // them.
    void write_back_records(Lane& L, ParticleArrays& s, std::size_t first, bool keep_records);
    // The contacts after the whole pass: in lanes on several threads, else as one lane.
    void run_contacts(ParticleArrays& s, std::vector<Event>& events);
    void finish_step(ParticleArrays& s);
    Stream stream(ParticleArrays& s, std::uint32_t i) {
        return Stream{seed_, domain_, s.contact[i].id, &s.contact[i].draws};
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
    bool sweep_by_offset_ = true;
    const Dynamics* dynamics_ = nullptr;
    double t0_ = 0, dt_ = 0;

    // Per-step working arrays; their capacity is kept, so a step allocates nothing.
    std::vector<std::int32_t> path_of_;          // the record's code (record()), or -1: the chord
    std::vector<std::uint32_t> relaunch_order_;  // this step's resting particles, by number
    std::vector<Lane> lanes_;                    // lanes_[0] alone when contacts run serially
    std::size_t active_lanes_ = 1;
    std::vector<Rk45Piece> pieces_;  // dense timing with rk45: the paths' substeps
    double max_excursion_ = 0.0;
    // Per thread, the candidates found before any contact (collected by the lanes).
    std::vector<std::vector<Candidate>> found_;
    std::vector<Scratch> scratch_;
    std::uint64_t lane_steps_ = 0, lane_fallbacks_ = 0;
    bool force_lane_fallback_ = false;
    // Whether the step's contacts may be undone (several lanes, or tiles): then a particle's
    // fields are saved before its first contact, and a lane's neighbours are checked.
    bool undoable_ = false;
    bool written_back_ = false;  // lane 0's records are in the end arrays already (tiles)
    Tiles tiles_;
    bool fusion_enabled_ = true;
    std::size_t tile_places_ = kTilePlaces, fuse_min_ = kFuseMin;
    double last_pass_excursion_ = 0.0;  // the previous step's, for the tiles' bound
    // The largest x_start - x_end of the integrator's pass so far (every thread's chunks).
    double pass_upstream() const {
        double upstream = 0.0;
        for (const Scratch& sc : scratch_) upstream = std::max(upstream, sc.upstream);
        return upstream;
    }
    std::uint64_t fused_steps_ = 0, fused_fallbacks_ = 0;
    ContactCounters counters_;
    double bed_seconds_ = 0, pair_seconds_ = 0;
};

}  // namespace bedload
