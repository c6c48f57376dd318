// engine/parallel.hpp: an error inside a parallel chunk reaches the caller (an exception
// may not leave an OpenMP region), and it is the first chunk's, whatever the threads.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "engine/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace bedload;

namespace {

TEST(Parallel, TheFirstChunksErrorReachesTheCaller) {
#ifdef _OPENMP
    const int saved = omp_get_max_threads();
    omp_set_num_threads(2);
#endif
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
#ifdef _OPENMP
    omp_set_num_threads(saved);
#endif
}

}  // namespace
