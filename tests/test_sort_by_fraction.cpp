// The contacts' bucket sort (engine/sort_by_fraction.hpp) gives std::sort's order: spread
// fractions, ties in r broken by the rest of the key, a pile at r = 0 (overlaps at the
// step's start) and r = 1, and fractions out of [0, 1].
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/rng.hpp"
#include "engine/sort_by_fraction.hpp"

using namespace bedload;

namespace {

struct Key {
    double r;
    std::uint32_t number;
    bool operator==(const Key& o) const { return r == o.r && number == o.number; }
};
bool before(const Key& a, const Key& b) {
    return a.r < b.r || (a.r == b.r && a.number < b.number);
}

std::vector<Key> keys(std::size_t n, int pattern) {
    std::vector<Key> v(n);
    for (std::size_t k = 0; k < n; ++k) {
        double r = random_at(5, StreamDomain::placement, k, std::uint64_t(pattern));
        if (pattern == 1) r = std::round(r * 8.0) / 8.0;  // many equal fractions
        if (pattern == 2 && k % 3 == 0) r = 0.0;          // a pile at the start
        if (pattern == 2 && k % 7 == 0) r = 1.0;          // and at the end
        if (pattern == 3) r = r * 1.2 - 0.1;              // a little out of [0, 1]
        v[k] = Key{r, std::uint32_t((k * 2654435761u) % 100003u)};
    }
    return v;
}

TEST(SortByFraction, GivesStdSortsOrder) {
    std::vector<Key> scratch;
    std::vector<std::size_t> starts;
    for (int pattern = 0; pattern < 4; ++pattern)
        for (std::size_t n : {0u, 1u, 63u, 64u, 65u, 1000u, 20000u}) {
            std::vector<Key> got = keys(n, pattern), want = got;
            std::sort(want.begin(), want.end(), before);
            sort_by_fraction(
                got, scratch, starts, [](const Key& k) { return k.r; }, before);
            EXPECT_EQ(got, want) << "pattern " << pattern << ", n = " << n;
        }
}

TEST(SortByFraction, AllocatesNothingOnceItsScratchHasGrown) {
    std::vector<Key> scratch;
    std::vector<std::size_t> starts;
    std::vector<Key> v = keys(5000, 0);
    v.reserve(5000);
    sort_by_fraction(
        v, scratch, starts, [](const Key& k) { return k.r; }, before);
    // The two buffers trade places at each sort: both keep their capacity.
    const Key* a = v.data();
    const Key* b = scratch.data();
    for (int round = 0; round < 3; ++round) {
        const std::vector<Key> fresh = keys(5000, round);
        v.assign(fresh.begin(), fresh.end());  // into the capacity it has
        sort_by_fraction(
            v, scratch, starts, [](const Key& k) { return k.r; }, before);
        EXPECT_TRUE((v.data() == a && scratch.data() == b) ||
                    (v.data() == b && scratch.data() == a));
    }
}

}  // namespace
