// Lanes: the contacts after the integrator's pass on several threads at once. The sorted
// order is cut at gaps that no contact can cross this step, each lane runs the contacts
// of its stretch in time order (run_lane), and the lanes' events merge back into the one
// lane's order. A lane that meets another lane's particle, or paths that end up within d
// of each other across a cut, undo the step's contacts, which then run again as one lane:
// bitwise the same result on any thread count (see docs/performance.md, "Lanes: two
// threads in the contact stage").
#include <exception>
#include <limits>

#include "engine/parallel.hpp"
#include "engine/scheduler.hpp"

namespace bedload {

bool ContactScheduler::run_in_lanes(ParticleArrays& s, double upstream) {
    const std::size_t n = s.size();
    const auto threads = std::size_t(max_threads());
    // With threads, a large system, chord paths (paper and ordered timing; dense paths are
    // all records of lane 0) and a broad phase to cut along.
    const bool lanes = options_.lanes && threads > 1 && n >= kParallelMin && !dense_mode_ &&
                       pairs_on_ && threads <= 32 && split_lanes(s, threads);
    active_lanes_ = lanes ? threads : 1;
    undoable_ = lanes;
    if (!lanes) return false;
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        lanes_[l].max_excursion = max_excursion_;
        lanes_[l].max_upstream = upstream;
    }
    ++diagnostics_.lane_steps;
    std::exception_ptr error;
    bool conflict = false;
#pragma omp parallel for schedule(static, 1) num_threads(int(active_lanes_)) reduction(|| \
                                                                                       : conflict)
    for (std::ptrdiff_t l = 0; l < std::ptrdiff_t(active_lanes_); ++l) {
        ContactLane& L = lanes_[std::size_t(l)];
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
    if (!(conflict || options_.force_undo || !lanes_stayed_apart(s))) return true;
    ++diagnostics_.lane_fallbacks;
    undo_lanes(s);
    active_lanes_ = 1;
    undoable_ = false;
    return false;
}

void ContactScheduler::collect_candidates(ContactLane& L) {
    // Straight from the threads' lists, on the lane's own thread: no serial merge, and
    // the lane's pool is written by the thread that reads it. (The lane is empty: every
    // lane is cleared at the start of the step, and again when undone.)
    const bool split = active_lanes_ > 1;
    for (const std::vector<Candidate>& found : found_)
        for (std::size_t k = 0; k < found.size(); ++k) {
            const Candidate& c = found[k];
            if (split && k + 2 * kPrefetchAhead < found.size()) {
                // A lane asks each candidate's place: scattered reads, each a miss unasked.
                broad_.prefetch_place(found[k + 2 * kPrefetchAhead].i);
                broad_.prefetch_place(found[k + 2 * kPrefetchAhead].j);
            }
            if (split && !L.holds(broad_.place(c.i))) continue;
            if (split && c.j != c.i && !L.holds(broad_.place(c.j))) L.conflict = true;
            L.add_initial(c);
        }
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

void ContactScheduler::undo_lanes(ParticleArrays& s) {
    for (std::size_t l = 0; l < active_lanes_; ++l) {
        ContactLane& L = lanes_[l];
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

void ContactScheduler::merge_lane_events(std::vector<Event>& events) const {
    std::size_t heads[64] = {};
    for (;;) {
        std::size_t best = active_lanes_;
        for (std::size_t l = 0; l < active_lanes_; ++l) {
            const ContactLane& L = lanes_[l];
            if (heads[l] == L.events.size()) continue;
            if (best == active_lanes_ ||
                lanes_[best].event_keys[heads[best]] > L.event_keys[heads[l]])
                best = l;
        }
        if (best == active_lanes_) break;
        events.push_back(lanes_[best].events[heads[best]++]);
    }
}

}  // namespace bedload
