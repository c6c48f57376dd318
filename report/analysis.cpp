#include "report/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <numeric>

#include "core/physics.hpp"

namespace bedload::report {

Estimate difference(const Estimate& a, const Estimate& b) {
    Estimate d;
    d.value = a.value - b.value;
    d.se = std::hypot(a.se, b.se);
    d.method = a.method == b.method ? a.method : a.method + " / " + b.method;
    return d;
}

namespace {

double mean_of(const std::vector<double>& v) {
    return v.empty() ? kNaN : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
double stderr_of(const std::vector<double>& v) {
    if (v.size() < 2) return kNaN;
    const double m = mean_of(v);
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    return std::sqrt(ss / double(v.size() - 1) / double(v.size()));
}

Estimate linear(const std::vector<double>& x, const std::vector<double>& se,
                const std::vector<std::vector<double>>& blocks, const std::vector<double>& c) {
    Estimate e;
    if (c.size() != x.size() || x.empty()) return e;
    double v = 0, var = 0;
    bool se_ok = true;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (c[i] == 0) continue;
        if (!std::isfinite(x[i])) return e;
        v += c[i] * x[i];
        if (std::isfinite(se[i]))
            var += c[i] * c[i] * se[i] * se[i];
        else
            se_ok = false;
    }
    e.value = v;
    std::vector<double> per_block;
    for (const auto& row : blocks) {
        double b = 0;
        bool ok = true;
        for (std::size_t i = 0; i < row.size() && ok; ++i) {
            if (c[i] == 0) continue;
            if (!std::isfinite(row[i]))
                ok = false;
            else
                b += c[i] * row[i];
        }
        if (ok) per_block.push_back(b);
    }
    // Blocks keep the bins' correlation; use them whenever most blocks cover the bins.
    if (per_block.size() >= 3 && per_block.size() * 2 >= blocks.size()) {
        e.se = stderr_of(per_block);
        e.method = fmt::format("{} blocks", per_block.size());
    } else if (se_ok) {
        e.se = std::sqrt(var);
        e.method = "bins";
    }
    return e;
}

}  // namespace

Estimate linear_pdf(const Profile& p, const std::vector<double>& c) {
    return linear(p.pdf, p.pdf_se, p.block_pdf, c);
}
Estimate linear_u(const Profile& p, const std::vector<double>& c) {
    return linear(p.u, p.u_se, p.block_u, c);
}

namespace {

// Rows of (X^T X)^-1 X^T for the columns `cols` (1, y, hinge) over the used bins.
std::vector<std::vector<double>> lsq_rows(const std::vector<std::vector<double>>& design,
                                          const std::vector<bool>& use) {
    const std::size_t n = design.size(), k = design.empty() ? 0 : design[0].size();
    std::vector<std::vector<double>> a(k, std::vector<double>(k, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
        if (!use[i]) continue;
        for (std::size_t r = 0; r < k; ++r)
            for (std::size_t c = 0; c < k; ++c) a[r][c] += design[i][r] * design[i][c];
    }
    // Invert by Gauss-Jordan with partial pivoting (k <= 3).
    std::vector<std::vector<double>> inv(k, std::vector<double>(k, 0.0));
    for (std::size_t r = 0; r < k; ++r) inv[r][r] = 1;
    for (std::size_t col = 0; col < k; ++col) {
        std::size_t piv = col;
        for (std::size_t r = col + 1; r < k; ++r)
            if (std::fabs(a[r][col]) > std::fabs(a[piv][col])) piv = r;
        if (std::fabs(a[piv][col]) < 1e-12) return {};
        std::swap(a[piv], a[col]);
        std::swap(inv[piv], inv[col]);
        const double d = a[col][col];
        for (std::size_t c = 0; c < k; ++c) {
            a[col][c] /= d;
            inv[col][c] /= d;
        }
        for (std::size_t r = 0; r < k; ++r) {
            if (r == col) continue;
            const double f = a[r][col];
            for (std::size_t c = 0; c < k; ++c) {
                a[r][c] -= f * a[col][c];
                inv[r][c] -= f * inv[col][c];
            }
        }
    }
    std::vector<std::vector<double>> rows(k, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
        if (!use[i]) continue;
        for (std::size_t r = 0; r < k; ++r)
            for (std::size_t c = 0; c < k; ++c) rows[r][i] += inv[r][c] * design[i][c];
    }
    return rows;
}

}  // namespace

std::vector<double> slope_weights(const std::vector<double>& y, const std::vector<bool>& use) {
    std::vector<std::vector<double>> design;
    for (double yi : y) design.push_back({1.0, yi});
    if (std::count(use.begin(), use.end(), true) < 3) return {};
    auto rows = lsq_rows(design, use);
    return rows.empty() ? std::vector<double>{} : rows[1];
}

std::vector<double> hinge_weights(const std::vector<double>& y, const std::vector<bool>& use,
                                  double yb, double* rss_out, const std::vector<double>* u) {
    std::vector<std::vector<double>> design;
    for (double yi : y) design.push_back({1.0, yi, std::max(0.0, yi - yb)});
    auto rows = lsq_rows(design, use);
    if (rows.empty()) return {};
    if (rss_out && u) {
        double a = 0, b = 0, c = 0;
        for (std::size_t i = 0; i < y.size(); ++i) {
            if (!use[i]) continue;
            a += rows[0][i] * (*u)[i];
            b += rows[1][i] * (*u)[i];
            c += rows[2][i] * (*u)[i];
        }
        double rss = 0;
        for (std::size_t i = 0; i < y.size(); ++i) {
            if (!use[i]) continue;
            const double r = (*u)[i] - (a + b * y[i] + c * std::max(0.0, y[i] - yb));
            rss += r * r;
        }
        *rss_out = rss;
    }
    return rows[2];
}

std::string to_string(Verdict v) {
    switch (v) {
        case Verdict::reproduced:
            return "Reproduced";
        case Verdict::not_reproduced:
            return "Not reproduced";
        case Verdict::untestable:
            return "Not tested";
    }
    return "";
}

InflectionFit fit_inflection(const Profile& p) {
    InflectionFit fit;
    const std::size_t n = p.bins();
    std::vector<bool> use(n, false);
    for (std::size_t i = 0; i < n; ++i)
        use[i] = p.y[i] >= 1.5 && p.pdf[i] >= kWellSampled && std::isfinite(p.u[i]);
    double best = kNaN;
    const double w = p.bin_width();
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double yb = p.y[k] + 0.5 * w;
        if (yb < kBreakLow - 1.0 || yb > kBreakHigh + 1.0) continue;
        int below = 0, above = 0;
        for (std::size_t i = 0; i < n; ++i)
            if (use[i]) (p.y[i] < yb ? below : above)++;
        if (below < 3 || above < 3) continue;
        double rss = kNaN;
        if (hinge_weights(p.y, use, yb, &rss, &p.u).empty()) continue;
        if (!std::isfinite(best) || rss < best) {
            best = rss;
            fit.break_y = yb;
        }
    }
    if (!std::isfinite(fit.break_y)) return fit;
    const auto c = hinge_weights(p.y, use, fit.break_y);
    fit.change = linear_u(p, c);
    // The intercept and slope for drawing the fit.
    std::vector<std::vector<double>> design;
    for (double yi : p.y) design.push_back({1.0, yi, std::max(0.0, yi - fit.break_y)});
    const auto rows = lsq_rows(design, use);
    fit.a = fit.b = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!use[i]) continue;
        fit.a += rows[0][i] * p.u[i];
        fit.b += rows[1][i] * p.u[i];
        if (!std::isfinite(fit.lo)) fit.lo = p.y[i];
        fit.hi = p.y[i];
    }
    return fit;
}

Distribution describe(std::vector<double> v) {
    Distribution d;
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }),
            v.end());
    d.n = v.size();
    if (v.empty()) return d;
    std::sort(v.begin(), v.end());
    d.mean = mean_of(v);
    double ss = 0;
    for (double x : v) ss += (x - d.mean) * (x - d.mean);
    d.sd = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1)) : kNaN;
    auto q = [&](double f) {
        const double pos = f * double(v.size() - 1);
        const auto lo = std::size_t(std::floor(pos));
        const auto hi = std::min(v.size() - 1, lo + 1);
        return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
    };
    d.median = q(0.5);
    d.p10 = q(0.1);
    d.p90 = q(0.9);
    d.max = v.back();
    return d;
}

std::vector<double> common_edges(const std::vector<const std::vector<double>*>& samples, int bins,
                                 bool integer_bins) {
    std::vector<double> all;
    for (const auto* s : samples)
        for (double x : *s)
            if (std::isfinite(x)) all.push_back(x);
    std::vector<double> edges;
    if (all.empty() || bins < 1) return edges;
    std::sort(all.begin(), all.end());
    // The top 0.5 % is left out of the range so one long hop does not squash the rest.
    const double hi = all[std::min(all.size() - 1, std::size_t(0.995 * double(all.size())))];
    const double lo = std::min(0.0, all.front());
    if (integer_bins) {
        const double top = std::max(hi, lo + 1.0);
        const int step = std::max(1, int(std::ceil((top - lo) / bins)));
        for (double e = std::floor(lo) + 0.5; e <= top + step; e += step) edges.push_back(e);
        return edges;
    }
    const double width = (hi > lo ? hi - lo : 1.0) / bins;
    for (int i = 0; i <= bins; ++i) edges.push_back(lo + i * width);
    return edges;
}

Histogram histogram(const std::vector<double>& v, const std::vector<double>& edges) {
    Histogram h;
    h.edges = edges;
    if (edges.size() < 2) return h;
    h.density.assign(edges.size() - 1, 0.0);
    std::size_t n = 0;
    for (double x : v) {
        if (!std::isfinite(x)) continue;
        ++n;  // the density is of all hops, so the bins above the range keep their share
        if (x < edges.front() || x >= edges.back()) continue;
        const auto it = std::upper_bound(edges.begin(), edges.end(), x);
        const auto k = std::size_t(it - edges.begin()) - 1;
        h.density[k] += 1;
    }
    for (std::size_t k = 0; k < h.density.size(); ++k)
        h.density[k] = n ? h.density[k] / (double(n) * (edges[k + 1] - edges[k])) : kNaN;
    return h;
}

Estimate block_mean(const std::vector<double>& blocks) {
    std::vector<double> v;
    for (double x : blocks)
        if (std::isfinite(x)) v.push_back(x);
    Estimate e;
    e.value = mean_of(v);
    e.se = stderr_of(v);
    e.method = fmt::format("{} blocks", v.size());
    return e;
}

double critical_u_star(double tau_c, double s, double d) {
    return std::sqrt(tau_c * (s - 1.0) * kGravity * d);
}

double fernandez_luque_van_beek(double u_star, double u_star_c) {
    return 11.5 * (u_star - 0.7 * u_star_c);
}

}  // namespace bedload::report
