// The set of pairs collided in a step (engine/pair_set.hpp) answers as std::set does:
// through growth past its reserve, clustered keys (neighbours in x collide with each
// other), clears that reset only what was filled, and a second insertion of a pair.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "engine/pair_set.hpp"
#include "engine/rng.hpp"

using namespace bedload;

namespace {

std::uint64_t pair_of(std::uint32_t i, std::uint32_t j) {
    return PairSet::key(i, j);
}

TEST(PairSet, AnswersAsAnOrderedSetThroughGrowthAndClears) {
    PairSet set;
    set.reserve(16);
    std::set<std::uint64_t> oracle;
    for (std::uint64_t step = 0; step < 6; ++step) {
        set.clear();
        oracle.clear();
        // Far past the reserve in the later steps: the table grows and keeps its pairs.
        const std::size_t inserts = 40 << step;
        for (std::size_t k = 0; k < inserts; ++k) {
            const auto i = std::uint32_t(random_at(3, StreamDomain::placement, step, k) * 5000);
            const auto j =
                i + 1 + std::uint32_t(random_at(4, StreamDomain::placement, step, k) * 3);
            const bool added = set.insert(pair_of(i, j));
            EXPECT_EQ(added, oracle.insert(pair_of(i, j)).second);
        }
        EXPECT_EQ(set.size(), oracle.size());
        for (std::uint32_t i = 0; i < 5004; ++i)
            for (std::uint32_t j = i + 1; j < i + 5; ++j)
                ASSERT_EQ(set.contains(pair_of(i, j)), oracle.count(pair_of(i, j)) == 1)
                    << "step " << step << ", pair " << i << ", " << j;
    }
    set.clear();
    EXPECT_EQ(set.size(), 0u);
    EXPECT_FALSE(set.contains(pair_of(0, 1)));
}

TEST(PairSet, AnEmptySetHoldsNothing) {
    const PairSet none;  // never reserved: no table at all
    EXPECT_FALSE(none.contains(pair_of(1, 2)));
    EXPECT_EQ(none.size(), 0u);
}

}  // namespace
