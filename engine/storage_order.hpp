// Particle storage kept in x order. The broad phase sorts an index array by x every step,
// but the state arrays keep whatever order the particles had: over a long run, particles
// that are neighbours in x drift apart in memory, and every stage that reads a particle's
// neighbours (the pair candidates, the contacts in time order) misses the cache
// (Step/full_physics_shuffled against Step/full_physics at N = 1e6 shows how much).
//
// Every kStorageSortInterval steps the engine moves every per-particle array that carries
// over between steps into the broad phase's order (Engine::sort_storage), through the end
// arrays, which carry nothing. A particle keeps its number (ParticleArrays::id: its random
// streams, the events and the run file name it by that); only its slot in the arrays
// changes. The move is pure data movement, so the result does not depend on the thread
// count.
#pragma once
#include <array>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "engine/parallel.hpp"

namespace bedload {

// Steps between two sorts. Between them the storage drifts out of x order with the
// particles' relative motion; a sort costs about half a step, so sorting every step
// loses to never sorting, and every few dozen steps gains most (Ratios/storage_sort at
// 1e6 from a shuffled start; docs/bench.md has the intervals measured).
inline constexpr std::uint32_t kStorageSortInterval = 32;
// Below this the arrays fit in the cache and there is nothing to gain.
inline constexpr std::size_t kStorageSortMin = kParallelMin;

// Four arrays of n doubles whose contents are not needed: the sort's buffer. The engine
// lends it the end-of-step arrays, which every step's integrator writes before anything
// reads them (ParticleArrays::end_arrays).
using SortScratch = std::array<std::vector<double>*, 4>;

// Gathers a[order[k]] into slot k through the scratch: an element of up to 8 bytes into
// the first scratch array, a wider one (the contact records) as 8-byte words, one scratch
// array each. In parallel, and pure data movement.
template <class T>
void permute(std::vector<T>& a, const std::vector<std::uint32_t>& order,
             const SortScratch& scratch) {
    static_assert(std::is_trivially_copyable_v<T>);
    static_assert(sizeof(T) <= 8 || (sizeof(T) % 8 == 0 && sizeof(T) <= 32));
    if (a.empty()) return;  // an array this run does not use (turbulence, rk45)
    constexpr std::size_t words = sizeof(T) <= 8 ? 1 : sizeof(T) / 8;
    constexpr std::size_t width = sizeof(T) <= 8 ? sizeof(T) : 8;  // bytes of a word
    std::array<unsigned char*, 4> buffer{};
    for (std::size_t w = 0; w < words; ++w) {
        assert(scratch[w]->size() >= a.size() && order.size() == a.size());
        buffer[w] = reinterpret_cast<unsigned char*>(scratch[w]->data());
    }
    auto* data = reinterpret_cast<unsigned char*>(a.data());
    const std::uint32_t* from = order.data();
    for_chunks(a.size(), [&](std::size_t first, std::size_t last) {
        for (std::size_t k = first; k < last; ++k)
            for (std::size_t w = 0; w < words; ++w)
                std::memcpy(buffer[w] + k * width, data + from[k] * sizeof(T) + w * width, width);
    });
    for_chunks(a.size(), [&](std::size_t first, std::size_t last) {
        if constexpr (words == 1) {
            std::memcpy(data + first * sizeof(T), buffer[0] + first * sizeof(T),
                        (last - first) * sizeof(T));
        } else {
            for (std::size_t k = first; k < last; ++k)
                for (std::size_t w = 0; w < words; ++w)
                    std::memcpy(data + k * sizeof(T) + w * width, buffer[w] + k * width, width);
        }
    });
}

}  // namespace bedload
