// The broad phase's order (engine/broad_phase.hpp): whichever way it is reached (the
// chunks' insertion sorts and their seams, or a sort from scratch past the move budget),
// it is the one order by (x, index), on one thread or two, step after step.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "engine/broad_phase.hpp"
#include "engine/parallel.hpp"
#include "engine/rng.hpp"

using namespace bedload;

namespace {

std::vector<std::uint32_t> reference_order(const std::vector<double>& x) {
    std::vector<std::uint32_t> order(x.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return x[a] < x[b] || (x[a] == x[b] && a < b);
    });
    return order;
}

void expect_sorted(const BroadPhase& bp, const std::vector<double>& x, const char* what) {
    const std::vector<std::uint32_t> want = reference_order(x);
    ASSERT_EQ(bp.order(), want) << what;
    for (std::size_t k = 0; k < x.size(); ++k) {
        ASSERT_EQ(bp.keys()[k], x[want[k]]) << what << ", place " << k;
        ASSERT_EQ(bp.place(want[k]), k) << what << ", particle " << want[k];
    }
}

double uniform(std::uint64_t k, std::uint64_t j) {
    return random_at(3, StreamDomain::placement, k, j);
}

struct ThreadCount {
    int saved = omp_get_max_threads();
    explicit ThreadCount(int n) { omp_set_num_threads(n); }
    ~ThreadCount() { omp_set_num_threads(saved); }
};

class BroadPhaseOrder : public ::testing::TestWithParam<int> {};

TEST_P(BroadPhaseOrder, IsTheOneOrderByXAndIndexStepAfterStep) {
    const ThreadCount threads(GetParam());
    // Several chunks and a ragged last one; ties in x; a periodic domain of length L.
    const std::size_t n = kParallelMin + kChunk + 1234;  // parallel chunks, seams to repair
    const double length = double(n);
    PeriodicX periodic;
    periodic.enabled = true;
    periodic.length = length;
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = length * uniform(i, 0);
    x[17] = x[4000] = x[9000] = x[5];  // ties, across chunks
    BroadPhase bp;
    bp.build(x, periodic);  // shuffled: past the move budget, sorted from scratch
    expect_sorted(bp, x, "a shuffled start");
    for (int step = 1; step <= 20; ++step) {
        // Small moves, some past their neighbours and past the chunk seams; one particle
        // leaves at x = L and comes back at 0 (the longest insertion there is).
        for (std::size_t i = 0; i < n; ++i) x[i] += 3.0 * (uniform(i, std::uint64_t(step)) - 0.3);
        for (double& xi : x) periodic.wrap(xi);
        bp.build(x, periodic);
        expect_sorted(bp, x, "a nearly sorted step");
    }
    // Nearly still: a few particles pass a neighbour, one ties with its neighbour, and
    // every other run of places is found in order and left whole.
    for (std::size_t k : {std::size_t(3), std::size_t(100), kChunk - 1, kChunk + 7, n - 2}) {
        const std::uint32_t i = bp.order()[k], next = bp.order()[k + 1];
        x[i] = x[next] + 1e-3;
    }
    x[bp.order()[500]] = x[bp.order()[501]];
    bp.build(x, periodic);
    expect_sorted(bp, x, "a step with a few passes");
    // Reversed: every chunk goes past its budget.
    for (std::size_t i = 0; i < n; ++i) x[bp.order()[i]] = length - 1.0 - double(i);
    bp.build(x, periodic);
    expect_sorted(bp, x, "a reversed order");
}

INSTANTIATE_TEST_SUITE_P(Threads, BroadPhaseOrder, ::testing::Values(1, 2));

}  // namespace
