#include "core/fluid_column.hpp"

#include "core/physics.hpp"

namespace bedload {

FluidColumn::FluidColumn(const Physics& p, double bin_width, double top, double averaging)
    : rho_(p.rho), u_star_(p.flow.u_star), kappa_(p.flow.kappa), averaging_(averaging) {
    flow_.origin = p.flow.origin;
    flow_.bottom = p.flow.origin + p.flow.roughness / 30.0;
    flow_.width = bin_width;
    flow_.inv_width = 1.0 / bin_width;
    flow_.roughness = p.flow.roughness;
    const auto n = std::size_t(std::max(1.0, std::ceil((top - flow_.bottom) / bin_width)));
    flow_.last = double(n - 1);
    averaged_.assign(n, 0.0);
    fluid_.assign(n, 0.0);
    grains_.assign(n, 0.0);
    offset_.assign(n, 0.0);
    slope_.assign(n, 0.0);
    flow_.offset = offset_.data();
    flow_.slope = slope_.data();
    rebuild();
}

std::size_t FluidColumn::update(const std::vector<double>& taken) {
    const double a = averaging_;
    for (std::size_t k = 0; k < averaged_.size(); ++k)
        averaged_[k] = a * averaged_[k] + (1.0 - a) * taken[k];
    return rebuild();
}

std::size_t FluidColumn::rebuild() {
    // tau_p at the middle of bin k: every bin above it, and half of its own.
    const std::size_t n = averaged_.size();
    double above = 0.0;
    for (std::size_t k = n; k-- > 0;) {
        grains_[k] = above + 0.5 * averaged_[k];
        above += averaged_[k];
    }
    std::size_t clipped = 0;
    for (std::size_t k = 0; k < n; ++k) {
        // u*^2 - tau_p / rho: with tau_p = 0 exactly u* u*, whose square root is u*.
        const double shear = u_star_ * u_star_ - grains_[k] / rho_;
        const bool negative = !(shear > 0.0);
        clipped += negative && grains_[k] > 0.0 ? 1 : 0;
        const double kept = negative ? 0.0 : shear;
        fluid_[k] = rho_ * kept;
        slope_[k] = std::sqrt(kept) / kappa_;
    }
    // U continuous at each lower edge: offset_k + slope_k Lambda_k = offset_k-1 +
    // slope_k-1 Lambda_k. The lowest bin starts at the no-slip level, where Lambda = 0.
    offset_[0] = 0.0;
    for (std::size_t k = 1; k < n; ++k)
        offset_[k] = offset_[k - 1] + (slope_[k - 1] - slope_[k]) * flow_.log_height(edge(k));
    return clipped;
}

double FluidColumn::fluid_shear_at_bed() const {
    double taken = 0.0;
    for (const double t : averaged_) taken += t;
    return std::max(0.0, total_stress() - taken);
}

std::vector<double> FluidColumn::edge_velocities() const {
    // Each lower edge by its own bin's law, the top by the top bin's.
    std::vector<double> out;
    for (std::size_t k = 0; k < bins(); ++k) out.push_back(flow_.velocity_in(int(k), edge(k)));
    out.push_back(flow_.velocity_in(int(bins()) - 1, edge(bins())));
    return out;
}

double closure_residual(const std::vector<double>& edge_y, const std::vector<double>& edge_u,
                        const std::vector<double>& tau_fluid, double origin, double kappa,
                        double rho, double total_stress) {
    double worst = 0.0;
    for (std::size_t k = 0; k < tau_fluid.size() && k + 1 < edge_u.size(); ++k) {
        const double rise = edge_u[k + 1] - edge_u[k];
        const double span = std::log((edge_y[k + 1] - origin) / (edge_y[k] - origin));
        const double slope = rise / span;  // (y - y0) dU/dy, constant over the bin
        const double implied = rho * kappa * kappa * slope * slope;
        worst = std::max(worst, std::abs(implied - tau_fluid[k]) / total_stress);
    }
    return worst;
}

double fluid_closure_residual(const FluidColumn& column) {
    std::vector<double> edges;
    for (std::size_t k = 0; k <= column.bins(); ++k) edges.push_back(column.edge(k));
    return closure_residual(edges, column.edge_velocities(), column.fluid_stress(),
                            column.flow().origin, column.kappa(), column.rho(),
                            column.total_stress());
}

}  // namespace bedload
