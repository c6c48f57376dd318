// Particle storage kept in x order. The broad phase sorts an index array by x every step,
// but the state arrays keep whatever order the particles had: over a long run, particles
// that are neighbours in x drift apart in memory, and every stage that reads a particle's
// neighbours (the pair candidates, the contacts in time order) misses the cache. At
// N = 1e6 a start whose index order is unrelated to x ran at 0.64 of a sorted one
// (Step/full_physics_shuffled against Step/full_physics, before this sort existed).
//
// Every kStorageSortInterval steps the engine moves every per-particle array into the
// broad phase's order (Engine::sort_storage). A particle keeps its number
// (ParticleArrays::id: its random streams, the events and the run file name it by that);
// only its slot in the arrays changes. The move is pure data movement, so the result
// does not depend on the thread count.
#pragma once
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "engine/parallel.hpp"

namespace bedload {

// Steps between two sorts. Between them the storage drifts out of x order with the
// particles' relative motion; a sort costs about half a step (35 ms at N = 1e6, sorting
// every step). Ratios/storage_sort at 1e6 from a shuffled start, sorting every 1, 4, 8,
// 16, 32, 64 steps: 0.94, 1.25, 1.35, 1.46, 1.47-1.49, 1.37-1.43 times never sorting.
inline constexpr std::uint32_t kStorageSortInterval = 32;
// Below this the arrays fit in the cache and there is nothing to gain.
inline constexpr std::size_t kStorageSortMin = kParallelMin;

// Gathers a[order[k]] into slot k, one array at a time: an array of at most 8 bytes an
// element through one reused buffer, a wider one (the contact records) in place.
class Permutation {
  public:
    void reserve(std::size_t n) {
        buffer_.resize(8 * n);
        moved_.resize(n / 64 + 1);
    }

    template <class T>
    void apply(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (a.empty()) return;  // an array this run does not use (turbulence, rk45)
        if constexpr (sizeof(T) <= 8)
            gather(a, order);
        else
            follow_cycles(a, order);
    }

  private:
    template <class T>
    void gather(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
        assert(a.size() == order.size() && buffer_.size() >= 8 * a.size());
        unsigned char* buffer = buffer_.data();
        T* data = a.data();
        const std::uint32_t* from = order.data();
        for_chunks(a.size(), [&](std::size_t first, std::size_t last) {
            for (std::size_t k = first; k < last; ++k)
                std::memcpy(buffer + k * sizeof(T), data + from[k], sizeof(T));
        });
        for_chunks(a.size(), [&](std::size_t first, std::size_t last) {
            std::memcpy(data + first, buffer + first * sizeof(T), (last - first) * sizeof(T));
        });
    }

    // Along each cycle of the permutation, every slot takes the element its order names,
    // read before it is overwritten: a buffer for 32-byte records would cost 24 bytes per
    // particle more than the shared one. The order is nearly the storage's, so the cycles
    // are short and local. One thread.
    template <class T>
    void follow_cycles(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
        const std::size_t n = a.size();
        assert(order.size() == n && moved_.size() >= n / 64 + 1);
        std::fill(moved_.begin(), moved_.end(), 0);
        const auto mark = [&](std::size_t k) { moved_[k / 64] |= std::uint64_t(1) << (k % 64); };
        const auto marked = [&](std::size_t k) { return (moved_[k / 64] >> (k % 64)) & 1; };
        for (std::size_t start = 0; start < n; ++start) {
            if (marked(start)) continue;
            const T first = a[start];
            std::size_t k = start;
            for (;;) {
                mark(k);
                const std::size_t from = order[k];
                if (from == start) {
                    a[k] = first;
                    break;
                }
                a[k] = a[from];
                k = from;
            }
        }
    }

    std::vector<unsigned char> buffer_;
    std::vector<std::uint64_t> moved_;  // follow_cycles: the slots already filled
};

}  // namespace bedload
