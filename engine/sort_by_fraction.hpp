// Sorting contacts by their step fraction r in [0, 1]: a bucket sort, one bucket per
// element, each bucket sorted by the full order. The contacts of a step spread over
// [0, 1], so a bucket holds about one: O(n), where std::sort is O(n log n).
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

namespace bedload {

// Sorts `items` by `before`, a strict total order that sorts by fraction(item) first
// (fraction in [0, 1]; below 0 and NaN count as 0, above 1 as 1). `sorted` and `starts`
// are scratch, kept by the caller so that a sort allocates nothing once they have grown.
// Gives exactly std::sort's result (the order is total), in O(n) for spread fractions.
template <class T, class Fraction, class Before>
void sort_by_fraction(std::vector<T>& items, std::vector<T>& sorted,
                      std::vector<std::size_t>& starts, Fraction&& fraction, Before&& before) {
    const std::size_t count = items.size();
    if (count < 64) {
        std::sort(items.begin(), items.end(), before);
        return;
    }
    // The bucket is monotonic in the fraction, so sorting each sorts the whole, and equal
    // fractions share a bucket.
    const double buckets = double(count);
    const auto bucket_of = [&](const T& item) {
        const double r = fraction(item);
        return std::min(count - 1, std::size_t((r > 0.0 ? std::min(r, 1.0) : 0.0) * buckets));
    };
    starts.assign(count + 1, 0);
    for (const T& item : items) ++starts[bucket_of(item) + 1];
    for (std::size_t b = 0; b < count; ++b) starts[b + 1] += starts[b];
    sorted.resize(count);
    for (const T& item : items) sorted[starts[bucket_of(item)]++] = item;
    std::size_t first = 0;  // starts[b] is now the end of bucket b
    for (std::size_t b = 0; b < count; ++b) {
        const std::size_t last = starts[b];
        if (last - first > 1)
            std::sort(sorted.begin() + std::ptrdiff_t(first), sorted.begin() + std::ptrdiff_t(last),
                      before);
        first = last;
    }
    items.swap(sorted);
}

}  // namespace bedload
