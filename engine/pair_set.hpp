// The pairs that collided this step, for paper timing's rule of at most one collision per
// pair per step. A sorted vector would make each insertion O(C) and a step O(C^2) in
// its C collisions (memmove, in a dense flow at N = 1e5). This is an open-addressing
// hash set: O(1) insertion and lookup, cleared in O(C) (only the filled
// slots are reset), its capacity kept from step to step. Only membership is asked, so the
// slot order (the hash) cannot change a result.
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace bedload {

class PairSet {
  public:
    // The key of the pair of slots i and j, the same either way round.
    static std::uint64_t key(std::uint32_t i, std::uint32_t j) {
        return (std::uint64_t(std::min(i, j)) << 32) | std::max(i, j);
    }
    // Room for `pairs` without growing; the table stays at most half full.
    void reserve(std::size_t pairs) {
        if (2 * pairs > slots_.size()) rehash(table_size_for(pairs));
        filled_.reserve(pairs);
    }
    void clear() {
        for (const std::uint32_t k : filled_) slots_[k] = kEmpty;
        filled_.clear();
    }
    std::size_t size() const { return filled_.size(); }
    bool contains(std::uint64_t key) const {
        if (filled_.empty()) return false;
        for (std::size_t k = home(key);; k = (k + 1) & mask_) {
            if (slots_[k] == key) return true;
            if (slots_[k] == kEmpty) return false;
        }
    }
    // Adds `key` (from key(i, j)); false if it was there already.
    bool insert(std::uint64_t key) {
        if (2 * (filled_.size() + 1) > slots_.size()) reserve(2 * (filled_.size() + 1));
        std::size_t k = home(key);
        for (; slots_[k] != kEmpty; k = (k + 1) & mask_)
            if (slots_[k] == key) return false;
        slots_[k] = key;
        filled_.push_back(std::uint32_t(k));
        return true;
    }

  private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    static std::size_t table_size_for(std::size_t pairs) {
        std::size_t size = 64;
        while (size < 2 * pairs) size *= 2;
        return size;
    }
    std::size_t home(std::uint64_t key) const {
        // Fibonacci hashing: the high bits of the product mix both particles' numbers.
        return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_);
    }
    void rehash(std::size_t size) {
        std::vector<std::uint64_t> keys;
        keys.reserve(filled_.size());
        for (const std::uint32_t k : filled_) keys.push_back(slots_[k]);
        slots_.assign(size, kEmpty);
        mask_ = size - 1;
        shift_ = 64 - std::countr_zero(size);  // size is a power of two
        filled_.clear();
        filled_.reserve(size / 2);
        for (const std::uint64_t key : keys) insert(key);
    }

    std::vector<std::uint64_t> slots_;
    std::vector<std::uint32_t> filled_;  // the slots in use, for clear()
    std::size_t mask_ = 0;
    int shift_ = 64;
};

}  // namespace bedload
