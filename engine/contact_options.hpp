// The contact stage's switches and diagnostics, for tests and benchmarks. A switch
// changes where or how the contacts are found and run, never a bit of the run: each names
// the benchmark row that measures what it gains (docs/performance.md).
#pragma once
#include <cstddef>
#include <cstdint>

namespace bedload {

struct ContactOptions {
    // The pair sweep takes its dense chunks by offset (pair_sweep.cpp) or, like its dilute
    // ones, one place at a time: the same pairs either way (Ratios/sweep_by_offset).
    bool sweep_by_offset = true;
    // Tile fusion (contact_tiles.cpp): from fuse_min particles on, the contacts of each
    // tile of about tile_places sorted places run inside the integrator's pass
    // (Ratios/tile_fusion).
    bool tile_fusion = true;
    std::size_t tile_places = 4096, fuse_min = 262144;
    // Every step whose contacts ran in fused tiles is undone and run again as one lane:
    // the tests' check that the undo is exact.
    bool force_undo = false;
};

// How often the optimisations ran, and how often they were undone.
struct ContactDiagnostics {
    // Steps whose contacts ran fused into the pass, and those undone and run after it.
    std::uint64_t fused_steps = 0, fused_fallbacks = 0;
    // Chunks of places the pair sweep took by offset (dense chunks), and the places it
    // then swept one partner at a time past the vector passes.
    std::uint64_t chunks_swept_by_offset = 0, places_swept_past_offsets = 0;
};

}  // namespace bedload
