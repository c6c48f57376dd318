// The lanes the contacts run in: lane 0 after the integrator's pass, and one lane per
// thread for the tiles fused into the pass (contact_tiles.cpp). What the lanes share: the
// candidates they start from, the check that no contact joined two lanes across their
// cuts, the undo of a step's contacts, and the merge of their events into the one lane's
// order, so that where the contacts ran never changes a bit.
#include <exception>
#include <limits>

#include "engine/parallel.hpp"
#include "engine/scheduler.hpp"

namespace bedload {

void ContactScheduler::collect_candidates(ContactLane& L) {
    // Straight from the threads' lists, in their order: no serial merge. (The lane is
    // empty: every lane is cleared at the start of the step, and again when undone.)
    for (const std::vector<Candidate>& found : found_)
        for (const Candidate& c : found) L.add_initial(c);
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
