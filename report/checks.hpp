// The checks table: what each run file says about itself (conservation, overlap, NaN,
// convergence, ...), a determinism check that re-runs the stored scene, and the hard cases.
#pragma once
#include <vector>

#include "report/inputs.hpp"
#include "report/run_data.hpp"

namespace bedload::report {

// Tolerances stated in the report next to each check.
inline constexpr double kMomentumTolerance = 1e-12;     // relative, per collision
inline constexpr double kOverlapToleranceExact = 1e-9;  // in d, ordered and dense timing
inline constexpr double kOverlapTolerancePaper = 0.25;  // in d, the paper's once-per-step timing
inline constexpr double kPdfNormTolerance = 1e-9;
inline constexpr double kOverflowTolerance = 1e-3;     // samples above stats.max_height_d
inline constexpr double kTransportConsistency = 0.01;  // relative

std::vector<CheckRow> run_checks(const RunData& r);

// Re-runs the run's effective scene on one thread and compares every dataset bit for bit.
// Skipped (and said so) when the run is unusable, was written by another code version, or
// took longer than `limit_s`.
struct DeterminismResult {
    CheckRow row;
    bool skipped = false;
    double wall_s = 0;
};
DeterminismResult determinism_check(const RunData& r, const fs::path& work_dir, double limit_s);

}  // namespace bedload::report
