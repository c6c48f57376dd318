// The sweep's summary: per run, every scalar of `inspect`'s stats and the derived
// statistics (collisions per particle per second, the collisional share, the layer's top,
// each finding's test statistic); per point, their mean over replicas, its standard error
// and a 95 % Student-t interval. Written to DIR/sweep.h5 and DIR/sweep.csv (docs/sweep.md).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/sweep_plan.hpp"
#include "report/run_data.hpp"

namespace bedload::app {

// One statistic of one run; NaN when the run does not have it.
struct RunStatistics {
    std::vector<std::string> names;
    std::vector<double> values;
};

// The statistics of a group run of the scene `scene`, its findings tested against `single`
// (may be null).
RunStatistics run_statistics(const report::RunData& group, const Scene& scene,
                             const report::RunData* single);

// The largest over y of Φ_c(y)/W(y) (docs/sweep.md): the collisional upward momentum flux
// across height y against the immersed weight of the moving grains above y, in the run `r`
// of the scene `s`.
double collisional_share(const report::RunData& r, const Scene& s);
// The height (centre, in d) below which the grains spend 99.5 % of the time.
double layer_top_over_d(const report::Profile& p);

// Mean, standard error and the 95 % Student-t interval (R − 1 dof) of the finite values;
// the last three NaN when fewer than two.
struct Moments {
    double mean, se, lo, hi;
    int n;
};
Moments ensemble(const std::vector<double>& x);

// Run files read as their runs end, while the next ones run, so that the summary does not
// read them all after the last: what it needs of each (report::RunParts::statistics), by
// path, within a memory budget; a file not read here (over the budget, unreadable, or from
// another rank) is read by the summary itself.
class RunReads {
  public:
    void read(const std::string& path);
    std::optional<report::RunData> take(const std::string& path);

  private:
    static constexpr std::size_t kBudgetBytes = std::size_t(256) << 20;
    std::map<std::string, report::RunData> runs_;
    std::size_t bytes_ = 0;
};

// Reads every run of the plan under `dir`/runs (those in `reads` from there) and writes
// `dir`/sweep.h5 and sweep.csv, each through a temporary file renamed into place.
void write_summary(const SweepPlan& plan, const std::string& dir, RunReads* reads = nullptr);

}  // namespace bedload::app
