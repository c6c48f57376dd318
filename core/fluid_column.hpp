// The coupled fluid column (effect fluid_coupling, docs/fluid-coupling.md): the mean
// streamwise velocity U(y) of a flow that the grains slow down. The total shear stress of
// the constant-stress layer, rho u*^2, is carried by the fluid and the grains,
//   rho u*^2 = tau_f(y) + tau_p(y),
// tau_p(y) being the streamwise impulse per unit time and bed area the fluid gives the
// grains above y. Prandtl's mixing length l = kappa (y - y0) closes it, tau_f = rho l^2
// (dU/dy)^2, integrated exactly over each bin with tau_f held at the bin's middle value:
//   U(y) = U_k + sqrt(tau_f,k / rho) / kappa ln((y - y0) / (y_k - y0)),
// from U = 0 at the no-slip level y0 + ks/30. With tau_p = 0 this is the log law of
// core/flow.hpp bit for bit.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace bedload {

struct Physics;

// What a grain's forces look U up in: a view of the column (its arrays are the column's).
// Each bin's law is written against the log law's own log, Lambda(y) = ln(30 (y - y0) / ks):
//   U(y) = offset_k + slope_k Lambda(y),   offset_k = U_k - slope_k Lambda(y_k),
// which is the closure's form above, so that the lookup is the log law's arithmetic (one
// division by ks, one log) and a bin index with two loads. With tau_p = 0 every slope is
// u*/kappa and every offset 0: the column is the log law bit for bit.
struct ColumnFlow {
    double origin = 0;               // y0 [m]
    double bottom = 0;               // the no-slip level y0 + ks/30 [m]
    double width = 1;                // bin width [m]
    double inv_width = 1;            // 1 / bin width [1/m]
    double last = 0;                 // the top bin's index (heights above it use its law)
    double roughness = 1;            // ks [m]
    const double* offset = nullptr;  // offset_k per bin [m/s]
    const double* slope = nullptr;   // sqrt(tau_f / rho) / kappa per bin [m/s]

    // The lower edge y_k of bin k [m].
    [[gnu::always_inline]] double edge(int k) const { return bottom + double(k) * width; }
    // The bin of height y: below the no-slip level the lowest, above the column the top.
    [[gnu::always_inline]] int bin(double y) const {
        return int(std::min(std::max((y - bottom) * inv_width, 0.0), last));
    }
    // Lambda(y), as the log law computes it: 0 below the no-slip level (ln 1).
    [[gnu::always_inline]] double log_height(double y) const {
        const double arg = 30.0 * (y - origin) / roughness;
        return std::log(std::max(arg, 1.0));
    }
    // U at height y by bin k's law.
    [[gnu::always_inline]] double velocity_in(int k, double y) const {
        return offset[k] + slope[k] * log_height(y);
    }
    // U(y). Below the no-slip level Lambda = 0 and the lowest bin's offset is 0: U = 0.
    [[gnu::always_inline]] double velocity(double y) const { return velocity_in(bin(y), y); }
};

class FluidColumn {
  public:
    // Bins of `bin_width` [m] from the no-slip level up to `top` [m]; `averaging` is
    // a = exp(-dt_u / T) of the grains' stress.
    FluidColumn(const Physics& p, double bin_width, double top, double averaging);
    FluidColumn(const FluidColumn&) = delete;  // flow() points into it
    FluidColumn& operator=(const FluidColumn&) = delete;

    const ColumnFlow& flow() const { return flow_; }
    std::size_t bins() const { return slope_.size(); }
    double bin_width() const { return flow_.width; }
    double edge(std::size_t k) const { return flow_.edge(int(k)); }             // [m]
    double centre(std::size_t k) const { return edge(k) + 0.5 * flow_.width; }  // [m]

    // Averages the grains' stress per bin, `taken` [Pa] (what the grains in each bin took
    // from the fluid over the last interval, per unit time and bed area), into the column:
    // tau_bar <- a tau_bar + (1 - a) taken; then rebuilds U. Returns the bins whose fluid
    // stress came out negative and was clipped to zero.
    std::size_t update(const std::vector<double>& taken);

    // The fluid shear at the bed, tau_f(0) = rho u*^2 - tau_p at the no-slip level, not
    // below zero [Pa]: what the pick-up of grains from the bed feels.
    double fluid_shear_at_bed() const;
    // Per bin, at its middle height: tau_f (clipped) and tau_p [Pa].
    const std::vector<double>& fluid_stress() const { return fluid_; }
    const std::vector<double>& grain_stress() const { return grains_; }
    // U at the bins' lower edges and at the top of the column [m/s] (bins() + 1 values).
    std::vector<double> edge_velocities() const;
    double total_stress() const { return rho_ * u_star_ * u_star_; }  // rho u*^2 [Pa]
    double rho() const { return rho_; }
    double kappa() const { return kappa_; }

    // The averaged stresses: what a checkpoint saves; restored() rebuilds U from them.
    template <class F>
    void visit_checkpoint(F&& f) {
        f(averaged_);
    }
    void restored() { rebuild(); }

  private:
    std::size_t rebuild();

    double rho_, u_star_, kappa_, averaging_;
    std::vector<double> averaged_;  // tau_bar per bin: the stress the grains in it take [Pa]
    std::vector<double> fluid_, grains_;
    std::vector<double> offset_, slope_;
    ColumnFlow flow_;
};

// The closure of the column from its edge velocities alone: per bin, the fluid stress
// that U's rise over the bin implies, rho kappa^2 ((U_k+1 - U_k) / ln((y_k+1 - y0) /
// (y_k - y0)))^2, against tau_f,k. Returns the largest difference over rho u*^2 (the
// lowest bin, whose lower edge is the no-slip level, by its log law against ks/30).
double closure_residual(const std::vector<double>& edge_y, const std::vector<double>& edge_u,
                        const std::vector<double>& tau_fluid, double origin, double kappa,
                        double rho, double total_stress);
double fluid_closure_residual(const FluidColumn& column);

}  // namespace bedload
