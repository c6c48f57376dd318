// The performance targets (docs/report.md, "Cost against N") as ratios measured in one
// benchmark run (`make bench`), each against its target. The machine is noisy, so every
// figure is a ratio to a baseline in the same run; the LAMMPS figure is a quoted anchor.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "report/inputs.hpp"

namespace bedload::report {

// Quoted, not measured: LAMMPS on one core of this machine [particle-steps/s].
inline constexpr double kLammpsAnchor = 16.6e6;
// The absolute target at N = 1e5 [particle-steps/s], and the bare-kernel rate it assumes.
inline constexpr double kTargetRate = 50e6;
inline constexpr double kIssueBareRate = 138e6;

struct BenchTarget {
    std::string quantity;      // HTML
    std::string compared;      // the benchmarks it is computed from (HTML)
    double value = kNaN;       // the measured ratio or value
    std::string measured;      // formatted, "not measured" when a benchmark is missing
    std::string target;        // HTML, "—" when there is none
    std::optional<bool> pass;  // nullopt: no target, or not measured
    std::string note;          // HTML
};

// The targets table. The families are those of bench/bench_step.cpp: Kernel/bare_rk4 (or
// any family whose name contains "bare"), Step/full_physics, Step/full_physics_threads
// (threads:1, threads:2), Step/all_pairs, Step/full_physics_shuffled, Step/dense,
// Step/full_physics_ordered, Ratios/interleaved (ratios it measured itself, as counters),
// Memory/full_physics, Output/trajectory_{double,float32},
// GroupRun_table1/timing:0.
std::vector<BenchTarget> bench_targets(const Bench& bench);

// The bare-kernel family of the run ("" when none) and its reference row: N = 1e5 when
// measured there, else its largest N.
std::string bare_family(const Bench& bench);
const BenchRow* bare_reference(const Bench& bench);

// Whether a family's items are particle-steps (not frames written or a memory probe).
bool particle_step_family(const std::string& family);

}  // namespace bedload::report
