// Broad phase: which particles can touch within this step. The bed-load layer is
// a few d high and long in x, so particles are kept sorted by x (nearly sorted
// from one step to the next, so insertion sort costs O(N)) and a query is a
// binary search plus a scan of the window. `all_pairs` is the test oracle.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "engine/boundaries.hpp"

namespace bedload {

class BroadPhase {
  public:
    explicit BroadPhase(bool all_pairs = false) : all_pairs_(all_pairs) {}

    // Sorts the particles by their start-of-step x (wrapped into [0, L) when periodic).
    void build(const std::vector<double>& x, const PeriodicX& periodic) {
        periodic_ = periodic;
        const std::size_t n = x.size();
        if (order_.size() != n) {
            order_.resize(n);
            for (std::size_t i = 0; i < n; ++i) order_[i] = std::uint32_t(i);
        }
        // Insertion sort on the previous order: O(N) when nearly sorted.
        for (std::size_t k = 1; k < n; ++k) {
            const std::uint32_t id = order_[k];
            const double key = x[id];
            std::size_t m = k;
            while (m > 0 &&
                   (x[order_[m - 1]] > key || (x[order_[m - 1]] == key && order_[m - 1] > id))) {
                order_[m] = order_[m - 1];
                --m;
            }
            order_[m] = id;
        }
        keys_.resize(n);
        for (std::size_t k = 0; k < n; ++k) keys_[k] = x[order_[k]];
    }

    // Calls f(j) for every particle whose start x lies in [lo, hi], periodic images included.
    template <class F>
    void for_each_in(double lo, double hi, F&& f) const {
        const std::size_t n = order_.size();
        if (all_pairs_ || (periodic_.enabled && hi - lo >= periodic_.length)) {
            for (std::size_t k = 0; k < n; ++k) f(order_[k]);
            return;
        }
        scan(lo, hi, f);
        if (periodic_.enabled) {
            const double len = periodic_.length;
            if (lo < 0.0) scan(lo + len, std::min(hi + len, len), f);
            if (hi >= len) scan(std::max(lo - len, 0.0), hi - len, f);
        }
    }

    const std::vector<std::uint32_t>& order() const { return order_; }
    bool all_pairs() const { return all_pairs_; }

  private:
    template <class F>
    void scan(double lo, double hi, F& f) const {
        auto first = std::lower_bound(keys_.begin(), keys_.end(), lo);
        for (auto it = first; it != keys_.end() && *it <= hi; ++it)
            f(order_[std::size_t(it - keys_.begin())]);
    }

    bool all_pairs_;
    PeriodicX periodic_;
    std::vector<std::uint32_t> order_;
    std::vector<double> keys_;
};

}  // namespace bedload
