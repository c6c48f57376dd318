// Threads (OpenMP, optional). Work is split into fixed chunks of particles so that
// every particle takes the same code path, and every reduction is either exact (max,
// integer counts) or summed chunk by chunk in chunk order: results are bitwise the
// same whatever the thread count.
#pragma once
#include <algorithm>
#include <cstddef>
#include <exception>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace bedload {

inline int max_threads() {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}
inline int thread_id() {
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

// Particles per chunk of parallel work (a multiple of the vector width).
inline constexpr std::size_t kChunk = 4096;
// Below this many particles a stage runs on one thread. With 2 or 3 chunks one thread
// gets twice the other's work, and the step's serial parts weigh more: at N = 1e4 two
// threads run slower than one, from about 2e4 on faster (Ratios/interleaved).
inline constexpr std::size_t kParallelMin = 4 * kChunk;

inline std::size_t chunks(std::size_t n) {
    return (n + kChunk - 1) / kChunk;
}

inline int team_size() {
#ifdef _OPENMP
    return omp_get_num_threads();
#else
    return 1;
#endif
}

// The chunks of thread t of a team of `threads`: [first_chunk(t), first_chunk(t + 1)),
// contiguous (a thread keeps its particles from one stage to the next), split where a
// chunk's centre passes t n / threads. `schedule(static)` splits by chunk count, and at
// N = 1e5 (24 full chunks and a short one) gave one thread 13 full chunks and the other
// 12 and the short one: 53 % of the work, not 51 %.
inline std::size_t first_chunk(std::size_t t, std::size_t threads, std::size_t n) {
    const std::size_t count = chunks(n);
    if (t >= threads) return count;
    const std::size_t target = t * n / threads;  // exact: t n < 2^64 for any N here
    std::size_t c = 0;
    // centre(c) = first + (last - first) / 2, increasing in c.
    while (c < count && 2 * c * kChunk + (std::min(n, (c + 1) * kChunk) - c * kChunk) < 2 * target)
        ++c;
    return c;
}

// How a pass's chunks are shared among the threads.
// - contiguous: each thread takes its fixed share (first_chunk), and so keeps its
//   particles from one stage to the next (fused tiles rely on it: whose a tile is).
// - balanced: the threads take the chunks one at a time as they finish, so that a core
//   the machine slows takes fewer. For passes whose result does not depend on which
//   thread ran a chunk: exact reductions, per-chunk sums, per-thread lists whose merge
//   sorts by a total order.
enum class Share { contiguous, balanced };

// Runs body(first, last) over the fixed chunks of [0, n), on the threads when n is
// large. Small systems never enter a parallel region (forking a team of one still costs
// microseconds).
// An exception may not leave a parallel region (the program would terminate): the first
// chunk's exception, in chunk order, is kept and rethrown after it.
class ChunkErrors {
  public:
    template <class F>
    void run(std::ptrdiff_t chunk, F&& f) {
        try {
            f();
        } catch (...) {
#pragma omp critical(bedload_chunk_error)
            if (!error_ || chunk < chunk_) error_ = std::current_exception(), chunk_ = chunk;
        }
    }
    void rethrow() const {
        if (error_) std::rethrow_exception(error_);
    }

  private:
    std::exception_ptr error_;
    std::ptrdiff_t chunk_ = 0;
};

template <class Body>
void for_chunks(std::size_t n, Body&& body, Share share = Share::contiguous) {
    const auto count = std::ptrdiff_t(chunks(n));
    if (n < kParallelMin) {
        for (std::ptrdiff_t c = 0; c < count; ++c)
            body(std::size_t(c) * kChunk, std::min(n, std::size_t(c + 1) * kChunk));
        return;
    }
    ChunkErrors errors;
    if (share == Share::balanced) {
#pragma omp parallel for schedule(dynamic, 1)
        for (std::ptrdiff_t c = 0; c < count; ++c)
            errors.run(c, [&] {
                body(std::size_t(c) * kChunk, std::min(n, std::size_t(c + 1) * kChunk));
            });
        errors.rethrow();
        return;
    }
#pragma omp parallel
    {
        const auto t = std::size_t(thread_id()), threads = std::size_t(team_size());
        const std::size_t end = first_chunk(t + 1, threads, n);
        for (std::size_t c = first_chunk(t, threads, n); c < end; ++c)
            errors.run(std::ptrdiff_t(c), [&] { body(c * kChunk, std::min(n, (c + 1) * kChunk)); });
    }
    errors.rethrow();
}

// The largest body(first, last) over the chunks; max is exact, so the result does not
// depend on the thread split.
template <class Body>
double max_over_chunks(std::size_t n, double init, Body&& body, Share share = Share::contiguous) {
    const auto count = std::ptrdiff_t(chunks(n));
    double best = init;
    if (n < kParallelMin) {
        for (std::ptrdiff_t c = 0; c < count; ++c)
            best = std::max(
                best, body(std::size_t(c) * kChunk, std::min(n, std::size_t(c + 1) * kChunk)));
        return best;
    }
    ChunkErrors errors;
    if (share == Share::balanced) {
#pragma omp parallel for schedule(dynamic, 1) reduction(max : best)
        for (std::ptrdiff_t c = 0; c < count; ++c)
            errors.run(c, [&] {
                best = std::max(
                    best, body(std::size_t(c) * kChunk, std::min(n, std::size_t(c + 1) * kChunk)));
            });
        errors.rethrow();
        return best;
    }
#pragma omp parallel reduction(max : best)
    {
        const auto t = std::size_t(thread_id()), threads = std::size_t(team_size());
        const std::size_t end = first_chunk(t + 1, threads, n);
        for (std::size_t c = first_chunk(t, threads, n); c < end; ++c)
            errors.run(std::ptrdiff_t(c), [&] {
                best = std::max(best, body(c * kChunk, std::min(n, (c + 1) * kChunk)));
            });
    }
    errors.rethrow();
    return best;
}

}  // namespace bedload
