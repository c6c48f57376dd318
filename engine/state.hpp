// Per-particle state as a structure of arrays: one contiguous array per quantity.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

namespace bedload {

// The fields of a particle that a contact reads and the integrator does not, in one record:
// a contact at a scattered slot then brings in one line for them, not four. At N >= 1e5 the
// contact loop waits on each of a particle's lines (about fifteen), so fewer lines are less wait.
struct alignas(32) ContactFields {  // aligned: a record never straddles two lines
    std::uint64_t id = 0;           // the particle's stream key (its number in the run)
    std::uint64_t draws = 0;        // position in the particle's random stream
    // The bed patch under the particle: grain centres at origin + k * spacing,
    // and how many patches it has had (the patch's key in the particle's stream).
    double patch_origin = 0.0;
    std::uint64_t patch_count = 0;
};
static_assert(sizeof(ContactFields) == 32);

struct ParticleArrays {
    // Kinematic state at the start of the step (x is wrapped to [0, L) in periodic runs).
    std::vector<double> x, y, u, v;
    // The integrated state at the end of the step, before contacts. Every step's integrator
    // writes all of it before anything reads it: between steps it holds nothing (the
    // storage sort uses it as scratch).
    std::vector<double> x_end, y_end, u_end, v_end;
    std::vector<ContactFields> contact;  // what a contact reads and the kernel does not
    std::vector<std::uint8_t> resting;   // stopped on the bed, waiting for a relaunch
    std::vector<std::int64_t> wraps;     // periodic crossings, for unwrapped hop lengths
    // Whether the particle is on a bed patch (ContactFields::patch_origin): apart, because
    // the end-of-step pass clears it for every particle above the contact level.
    std::vector<std::uint8_t> patch_active;
    // Turbulence: the fluid velocity fluctuation each particle sees.
    std::vector<double> fluct_u, fluct_v;
    std::vector<std::uint64_t> turbulence_draws;  // position in the particle's turbulence stream
    // rk45: each particle's last accepted substep [s], carried to the next step.
    std::vector<double> substep;

    // Where particle `id` is stored: the inverse of id (Engine::sort_storage moves them).
    std::vector<std::uint32_t> slot_of_id;

    std::size_t size() const { return x.size(); }
    std::uint64_t id(std::size_t slot) const { return contact[slot].id; }

    // Every per-particle array indexed by slot that carries over from one step to the next,
    // for f(array): what a sort of the storage moves (storage_order.hpp). The end arrays
    // (end_arrays) carry nothing; slot_of_id is indexed by id and is rebuilt instead.
    template <class F>
    void for_each_carried_array(F&& f) {
        for (auto* a : {&x, &y, &u, &v, &fluct_u, &fluct_v, &substep}) f(*a);
        f(turbulence_draws);
        for (auto* a : {&resting, &patch_active}) f(*a);
        f(wraps);
        f(contact);
    }
    std::array<std::vector<double>*, 4> end_arrays() { return {&x_end, &y_end, &u_end, &v_end}; }

    // The turbulence and rk45 arrays stay empty in runs without them (memory per particle).
    void resize(std::size_t n, bool turbulence = true, bool adaptive_steps = true) {
        for (auto* a : {&x, &y, &u, &v, &x_end, &y_end, &u_end, &v_end}) a->assign(n, 0.0);
        fluct_u.assign(turbulence ? n : 0, 0.0);
        fluct_v.assign(turbulence ? n : 0, 0.0);
        substep.assign(adaptive_steps ? n : 0, 0.0);
        contact.assign(n, ContactFields{});
        for (std::size_t i = 0; i < n; ++i) contact[i].id = i;
        turbulence_draws.assign(turbulence ? n : 0, 0);
        resting.assign(n, 0);
        wraps.assign(n, 0);
        patch_active.assign(n, 0);
        slot_of_id.resize(n);
        for (std::size_t i = 0; i < n; ++i) slot_of_id[i] = std::uint32_t(i);
    }
};
// A new array must join for_each_carried_array, or a sort of the storage would leave it
// behind: 12 carried, 4 end arrays, slot_of_id.
static_assert(sizeof(ParticleArrays) == 17 * sizeof(std::vector<double>),
              "every per-particle array is listed in ParticleArrays::for_each_carried_array");

}  // namespace bedload
