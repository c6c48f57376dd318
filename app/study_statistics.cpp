#include "app/study_statistics.hpp"

#include <algorithm>
#include <cmath>

#include "core/physics.hpp"
#include "engine/rng.hpp"

namespace bedload::app {

double student_t_975(double dof) {
    // Two-sided 95 % quantiles of Student's t; between table entries, linear in 1/dof.
    static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306,
                                   2.262,  2.228, 2.201, 2.179, 2.160, 2.145, 2.131, 2.120,
                                   2.110,  2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
                                   2.060,  2.056, 2.052, 2.048, 2.045, 2.042};
    if (!(dof >= 1.0)) return table[0];
    if (dof <= 30.0) {
        const int lo = int(std::floor(dof));
        if (lo >= 30) return table[29];
        const double a = table[lo - 1], b = table[lo];
        const double w = (1.0 / lo - 1.0 / dof) / (1.0 / lo - 1.0 / (lo + 1));
        return a + (b - a) * w;
    }
    const double z = 1.959964;  // dof -> infinity
    return z + (table[29] - z) * (30.0 / dof);
}

double fitted_order(const std::vector<double>& dt, const std::vector<double>& err) {
    const std::size_t n = dt.size();
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = std::log(dt[i]), y = std::log(err[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double den = double(n) * sxx - sx * sx;
    return den > 0 ? (double(n) * sxy - sx * sy) / den : std::nan("");
}

double hermite_apex(double y0, double v0, double y1, double v1, double dt) {
    // y(s) = A s^3 + B s^2 + C s + y0 on s in [0, 1].
    const double C = dt * v0;
    const double B = 3.0 * (y1 - y0) - 2.0 * dt * v0 - dt * v1;
    const double A = 2.0 * (y0 - y1) + dt * v0 + dt * v1;
    auto at = [&](double s) { return ((A * s + B) * s + C) * s + y0; };
    double best = std::max(y0, y1);
    // y'(s) = 3A s^2 + 2B s + C = 0.
    const double a = 3.0 * A, b = 2.0 * B;
    if (std::abs(a) < 1e-300) {
        if (b != 0.0) {
            const double s = -C / b;
            if (s > 0 && s < 1) best = std::max(best, at(s));
        }
        return best;
    }
    const double disc = b * b - 4.0 * a * C;
    if (disc < 0) return best;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    for (double s : {q / a, q != 0.0 ? C / q : -1.0})
        if (s > 0 && s < 1) best = std::max(best, at(s));
    return best;
}

EnsembleMoments moments(const std::vector<SeedStatistics>& seeds) {
    EnsembleMoments out;
    out.m = seeds.size();
    const std::size_t bins = seeds.front().pdf.size();
    out.mean_pdf.assign(bins, 0.0);
    out.var_pdf.assign(bins, 0.0);
    for (const auto& s : seeds) {
        for (std::size_t k = 0; k < bins; ++k) out.mean_pdf[k] += s.pdf[k] / double(out.m);
        out.mean_u += s.mean_u / double(out.m);
    }
    for (const auto& s : seeds) {
        for (std::size_t k = 0; k < bins; ++k)
            out.var_pdf[k] += std::pow(s.pdf[k] - out.mean_pdf[k], 2) / double(out.m - 1);
        out.var_u += std::pow(s.mean_u - out.mean_u, 2) / double(out.m - 1);
    }
    return out;
}

double self_noise_floor(const EnsembleMoments& r, double bin_width) {
    double floor = 0;
    for (std::size_t k = 0; k < r.mean_pdf.size(); ++k)
        floor += std::sqrt(2.0 / kPi * 2.0 * r.var_pdf[k] / double(r.m)) * bin_width;
    return floor;
}

namespace {

double l1(const std::vector<double>& a, const std::vector<double>& b, double bin_width) {
    double sum = 0;
    for (std::size_t k = 0; k < a.size(); ++k) sum += std::abs(a[k] - b[k]) * bin_width;
    return sum;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const auto lo = std::size_t(std::floor(pos));
    const std::size_t hi = std::min(v.size() - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (pos - double(lo));
}

}  // namespace

// Compares an ensemble with the reference's: L1 of p(y/d) and the mean velocity.
void compare_statistics(StudyRow& row, const std::vector<SeedStatistics>& pt,
                        const std::vector<SeedStatistics>& ref, double bin_width, int bootstrap,
                        std::uint64_t key) {
    const EnsembleMoments a = moments(pt), r = moments(ref);
    row.pdf_l1 = l1(a.mean_pdf, r.mean_pdf, bin_width);
    // The L1 distance two ensembles of these sizes show from noise alone: E|N(0, s^2)| per bin.
    double floor = 0;
    for (std::size_t k = 0; k < a.mean_pdf.size(); ++k)
        floor += std::sqrt(2.0 / kPi * (a.var_pdf[k] / double(a.m) + r.var_pdf[k] / double(r.m))) *
                 bin_width;
    row.pdf_noise_floor = floor;
    // Percentile bootstrap over seeds, both ensembles resampled; deterministic draws.
    std::vector<double> samples;
    std::vector<double> pa(a.mean_pdf.size()), pr(a.mean_pdf.size());
    std::uint64_t draw = 0;
    for (int b = 0; b < bootstrap; ++b) {
        std::fill(pa.begin(), pa.end(), 0.0);
        std::fill(pr.begin(), pr.end(), 0.0);
        for (std::size_t i = 0; i < a.m; ++i) {
            const auto& s = pt[std::min(
                a.m - 1,
                std::size_t(random_at(key, StreamDomain::placement, 1, draw++) * double(a.m)))];
            for (std::size_t k = 0; k < pa.size(); ++k) pa[k] += s.pdf[k] / double(a.m);
        }
        for (std::size_t i = 0; i < r.m; ++i) {
            const auto& s = ref[std::min(
                r.m - 1,
                std::size_t(random_at(key, StreamDomain::placement, 2, draw++) * double(r.m)))];
            for (std::size_t k = 0; k < pr.size(); ++k) pr[k] += s.pdf[k] / double(r.m);
        }
        samples.push_back(l1(pa, pr, bin_width));
    }
    // The basic (reverse-percentile) interval: the noise biases L1 upward, and the
    // resampled L1 are biased once more, so reflecting them corrects the bias.
    row.pdf_l1_lo = std::max(0.0, 2.0 * row.pdf_l1 - percentile(samples, 0.975));
    row.pdf_l1_hi = std::max(0.0, 2.0 * row.pdf_l1 - percentile(samples, 0.025));
    // Mean velocity: Welch interval of the relative difference.
    row.mean_u = a.mean_u;
    const double ratio = a.mean_u / r.mean_u;
    row.mean_u_rel_diff = ratio - 1.0;
    const double va = a.var_u / double(a.m) / (r.mean_u * r.mean_u);
    const double vr = ratio * ratio * r.var_u / double(r.m) / (r.mean_u * r.mean_u);
    const double se = std::sqrt(va + vr);
    const double dof = (va + vr) * (va + vr) /
                       std::max(1e-300, va * va / double(a.m - 1) + vr * vr / double(r.m - 1));
    const double half = student_t_975(dof) * se;
    const double lo = row.mean_u_rel_diff - half, hi = row.mean_u_rel_diff + half;
    row.mean_u_rel_err = std::abs(row.mean_u_rel_diff);
    row.mean_u_err_lo = (lo <= 0 && hi >= 0) ? 0.0 : std::min(std::abs(lo), std::abs(hi));
    row.mean_u_err_hi = std::max(std::abs(lo), std::abs(hi));
    row.within_1pct =
        row.mean_u_rel_err <= 0.01 && std::max(0.0, row.pdf_l1 - row.pdf_noise_floor) <= 0.01;
}

}  // namespace bedload::app
