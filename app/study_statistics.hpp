// The accuracy study's ensemble statistics: moments over seeds, the L1 distance of
// p(y/d) with its bootstrap interval and noise floor, and the mean velocity's Welch
// interval (see docs/accuracy.md).
#pragma once
#include <cstdint>
#include <vector>

#include "app/study.hpp"

namespace bedload::app {

struct EnsembleMoments {
    std::vector<double> mean_pdf, var_pdf;
    double mean_u = 0, var_u = 0;
    std::size_t m = 0;
};
EnsembleMoments moments(const std::vector<SeedStatistics>& seeds);

// The L1 distance an ensemble shows against a second one of its own size from noise alone.
double self_noise_floor(const EnsembleMoments& r, double bin_width);

// Compares an ensemble with the reference's: L1 of p(y/d) and the mean velocity.
// `key` seeds the bootstrap's deterministic draws.
void compare_statistics(StudyRow& row, const std::vector<SeedStatistics>& pt,
                        const std::vector<SeedStatistics>& ref, double bin_width, int bootstrap,
                        std::uint64_t key);

}  // namespace bedload::app
