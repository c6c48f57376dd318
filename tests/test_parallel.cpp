// engine/parallel.hpp: an error inside a parallel chunk reaches the caller (an exception
// may not leave an OpenMP region), and it is the first chunk's, whatever the threads;
// the threads' shares of the chunks.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/parallel.hpp"

using namespace bedload;

namespace {

TEST(Parallel, TheFirstChunksErrorReachesTheCaller) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
    const std::size_t n = 5 * kChunk;
    const auto throw_from = [](std::size_t first) {
        if (first >= 2 * kChunk)
            throw std::runtime_error("chunk " + std::to_string(first / kChunk));
    };
    try {
        for_chunks(n, [&](std::size_t first, std::size_t) { throw_from(first); });
        ADD_FAILURE() << "for_chunks swallowed the error";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "chunk 2");
    }
    try {
        max_over_chunks(n, 0.0, [&](std::size_t first, std::size_t) {
            throw_from(first);
            return 1.0;
        });
        ADD_FAILURE() << "max_over_chunks swallowed the error";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "chunk 2");
    }
    EXPECT_EQ(max_over_chunks(n, 0.0, [](std::size_t first, std::size_t) { return double(first); }),
              double(4 * kChunk));
    omp_set_num_threads(saved);
}

// Balanced shares (chunks taken as threads finish) visit every chunk once, with its own
// bounds, give the same exact max, and still report the first chunk's error.
TEST(Parallel, BalancedSharesVisitEveryChunkOnce) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
    const std::size_t n = 7 * kChunk + 123;
    std::vector<std::atomic<int>> visits(chunks(n));
    std::atomic<bool> bounds_ok{true};
    for_chunks(
        n,
        [&](std::size_t first, std::size_t last) {
            ++visits[first / kChunk];
            if (first % kChunk != 0 || last != std::min(n, first + kChunk)) bounds_ok = false;
        },
        Share::balanced);
    for (std::size_t c = 0; c < visits.size(); ++c) EXPECT_EQ(visits[c].load(), 1) << "chunk " << c;
    EXPECT_TRUE(bounds_ok);
    EXPECT_EQ(
        max_over_chunks(
            n, -1.0, [](std::size_t, std::size_t last) { return double(last); }, Share::balanced),
        double(n));
    try {
        for_chunks(
            n,
            [&](std::size_t first, std::size_t) {
                if (first >= 3 * kChunk)
                    throw std::runtime_error("chunk " + std::to_string(first / kChunk));
            },
            Share::balanced);
        ADD_FAILURE() << "for_chunks swallowed the error";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "chunk 3");
    }
    omp_set_num_threads(saved);
}

}  // namespace

// The threads' shares of the chunks: contiguous, every chunk once, and balanced to within
// one chunk by particles (not by chunk count: at N = 1e5 the short last chunk goes with
// the second half).
TEST(Parallel, TheThreadsSharesAreContiguousAndBalanced) {
    for (const std::size_t n : {std::size_t(1), kChunk, 4 * kChunk, 100000ul, 1000000ul, 1234567ul})
        for (const std::size_t threads : {1ul, 2ul, 3ul, 8ul}) {
            SCOPED_TRACE(testing::Message() << "N = " << n << ", " << threads << " threads");
            EXPECT_EQ(first_chunk(0, threads, n), 0u);
            EXPECT_EQ(first_chunk(threads, threads, n), chunks(n));
            for (std::size_t t = 0; t < threads; ++t) {
                const std::size_t first = std::min(n, first_chunk(t, threads, n) * kChunk);
                const std::size_t last = std::min(n, first_chunk(t + 1, threads, n) * kChunk);
                ASSERT_LE(first, last);
                const double share = double(last - first), fair = double(n) / double(threads);
                EXPECT_LE(std::abs(share - fair), double(kChunk)) << "thread " << t;
            }
        }
    EXPECT_EQ(first_chunk(1, 2, 100000), 12u);  // 12 chunks and 13 (the short one)
}
