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

namespace {

std::vector<double> layer(const Profile& p, double lo, double hi) {
    std::vector<double> c(p.bins(), 0.0);
    for (std::size_t i = 0; i < p.bins(); ++i)
        if (p.y[i] >= lo && p.y[i] < hi) c[i] = p.bin_width();
    return c;
}

std::string est_text(const Estimate& e, int sig = 2) {
    if (!std::isfinite(e.value)) return "—";
    return fmt::format("{}", std::isfinite(e.se)
                                 ? fmt::format("{:.4g} ± {:.{}g}", e.value, e.se, sig)
                                 : fmt::format("{:.4g}", e.value));
}

// Two profiles on the same bins, or the comparison is not possible.
bool same_bins(const Profile& a, const Profile& b) {
    if (a.bins() != b.bins()) return false;
    for (std::size_t i = 0; i < a.bins(); ++i)
        if (std::fabs(a.y[i] - b.y[i]) > 1e-9) return false;
    return true;
}

}  // namespace

std::vector<Finding> evaluate_findings(const FindingInputs& in) {
    std::vector<Finding> out;
    out.reserve(6);  // add() hands out references into it
    auto add = [&](std::string id, std::string claim, std::string test) -> Finding& {
        Finding f;
        f.id = std::move(id);
        f.claim = std::move(claim);
        f.test = std::move(test);
        out.push_back(f);
        return out.back();
    };
    Finding& f1 =
        add("near-bed", "Collisions raise the existence density near the bed (fig. 7).",
            fmt::format("P(y/d < {:g}) = ∫ p dy/d over the near-bed layer; reproduced when "
                        "group − single > {:g} σ.",
                        kNearBedTop, kSigmas));
    Finding& f2 = add("mid-layer",
                      "Collisions lower the existence density in the middle of the layer (fig. 7).",
                      fmt::format("P({:g} ≤ y/d < {:g}); reproduced when group − single < −{:g} σ.",
                                  kNearBedTop, kMiddleTop, kSigmas));
    Finding& f3 =
        add("above-max",
            "Collisions carry some particles above the height a single particle reaches (fig. 7).",
            fmt::format("P(y/d > top of the single run's highest occupied bin) in the group run; "
                        "reproduced when > {:g} σ above zero.",
                        kSigmas));
    Finding& f4 =
        add("slower", "With collisions the particles are slower (fig. 8).",
            fmt::format("Mean of u/u*(group) − u/u*(single) over the bins with p ≥ {:g} in both, "
                        "weighted by the group's p; reproduced when < −{:g} σ.",
                        kWellSampled, kSigmas));
    Finding& f5 =
        add("gentler", "With collisions the velocity gradient is gentler in the middle (fig. 8).",
            fmt::format("Least-squares slope d(u/u*)/d(y/d) over the well-sampled bins in "
                        "{:g} ≤ y/d < {:g}; reproduced when group − single < −{:g} σ.",
                        kNearBedTop, kMiddleTop, kSigmas));
    Finding& f6 = add(
        "inflection",
        "With collisions the velocity profile has an inflection near y/d ≈ 5 (fig. 8).",
        fmt::format("Hinge fit u/u* = a + b y/d + c max(0, y/d − y_b) over the well-sampled bins "
                    "above y/d = 1.5, y_b chosen by least squares in [3, 7]; reproduced when "
                    "y_b ∈ [{:g}, {:g}], |c| > {:g} σ and |c| ≥ {:g} |b| for the group, and the "
                    "single run's c at the same y_b is within {:g} σ of zero.",
                    kBreakLow, kBreakHigh, kSigmas, kMinSlopeChange, kSigmas));

    const std::string missing = !in.group ? in.group_problem : !in.single ? in.single_problem : "";
    if (!in.group || !in.single || !same_bins(*in.single, *in.group)) {
        const std::string why =
            !missing.empty() ? missing : "the two runs use different height bins";
        for (auto& f : out) {
            f.verdict = Verdict::untestable;
            f.reason = "Cannot be tested: " + why + ".";
        }
        return out;
    }
    const Profile& s = *in.single;
    const Profile& g = *in.group;
    auto compare = [&](Finding& f, const Estimate& es, const Estimate& eg, bool want_higher,
                       const char* unit) {
        const Estimate d = difference(eg, es);
        f.single_text = est_text(es);
        f.group_text = est_text(eg);
        f.difference_text = est_text(d);
        f.diff = d.value;
        f.diff_se = d.se;
        if (!std::isfinite(d.value) || !std::isfinite(d.se)) {
            f.verdict = Verdict::untestable;
            f.reason = "Cannot be tested: no uncertainty for the difference.";
            return;
        }
        const double z =
            d.se > 0 ? d.value / d.se : (d.value == 0 ? 0.0 : std::copysign(1e9, d.value));
        const bool right_sign = want_higher ? d.value > 0 : d.value < 0;
        if (right_sign && std::fabs(z) > kSigmas) {
            f.verdict = Verdict::reproduced;
            f.reason = fmt::format("group − single = {}{} ({:.2f} σ).", est_text(d), unit, z);
        } else {
            f.verdict = Verdict::not_reproduced;
            f.reason = std::fabs(z) > kSigmas
                           ? fmt::format("The opposite holds: group − single = {}{} ({:.2f} σ).",
                                         est_text(d), unit, z)
                           : fmt::format(
                                 "The difference is within the noise: group − single = {}{} "
                                 "({:.2f} σ).",
                                 est_text(d), unit, z);
        }
    };
    compare(f1, linear_pdf(s, layer(s, 0, kNearBedTop)), linear_pdf(g, layer(g, 0, kNearBedTop)),
            true, "");
    compare(f2, linear_pdf(s, layer(s, kNearBedTop, kMiddleTop)),
            linear_pdf(g, layer(g, kNearBedTop, kMiddleTop)), false, "");

    // Above the single run's reach.
    {
        const double top = s.top();
        std::vector<double> c(g.bins(), 0.0);
        for (std::size_t i = 0; i < g.bins(); ++i)
            if (g.y[i] - 0.5 * g.bin_width() >= top - 1e-9) c[i] = g.bin_width();
        const Estimate eg = linear_pdf(g, c);
        f3.single_text = fmt::format("0 (reaches y/d = {:.2f})", top);
        f3.group_text = est_text(eg);
        f3.difference_text = est_text(eg);
        f3.diff = eg.value;
        f3.diff_se = eg.se;
        std::string hops;
        if (std::isfinite(in.single_max_hop) && std::isfinite(in.group_max_hop))
            hops = fmt::format(" Highest hop: {:.2f} d with collisions, {:.2f} d without.",
                               in.group_max_hop, in.single_max_hop);
        if (!std::isfinite(eg.value)) {
            f3.verdict = Verdict::untestable;
            f3.reason = "Cannot be tested.";
        } else if (eg.value > 0 && (eg.significant(kSigmas) || (eg.se == 0 && eg.value > 0))) {
            f3.verdict = Verdict::reproduced;
            f3.reason =
                fmt::format("{:.3g} of the group's time is spent above y/d = {:.2f} ({:.2f} σ).{}",
                            eg.value, top, eg.se > 0 ? eg.value / eg.se : 0.0, hops);
        } else {
            f3.verdict = Verdict::not_reproduced;
            f3.reason =
                fmt::format("The group's density above y/d = {:.2f} is {} (not beyond {:g} σ).{}",
                            top, est_text(eg), kSigmas, hops);
        }
    }

    // Slower: the group-weighted mean velocity difference at equal heights.
    {
        std::vector<double> cg(g.bins(), 0.0), cs(s.bins(), 0.0);
        double total = 0;
        for (std::size_t i = 0; i < g.bins(); ++i)
            if (g.pdf[i] >= kWellSampled && s.pdf[i] >= kWellSampled && std::isfinite(g.u[i]) &&
                std::isfinite(s.u[i]))
                total += g.pdf[i];
        for (std::size_t i = 0; i < g.bins() && total > 0; ++i)
            if (g.pdf[i] >= kWellSampled && s.pdf[i] >= kWellSampled && std::isfinite(g.u[i]) &&
                std::isfinite(s.u[i]))
                cg[i] = cs[i] = g.pdf[i] / total;
        compare(f4, linear_u(s, cs), linear_u(g, cg), false, " u*");
        if (std::isfinite(in.group_mean_u.value) && std::isfinite(in.single_mean_u.value)) {
            const Estimate d = difference(in.group_mean_u, in.single_mean_u);
            f4.reason += fmt::format(
                " Over all heights, the mean u/u* is {} with collisions and {} without "
                "(difference {}).",
                est_text(in.group_mean_u), est_text(in.single_mean_u), est_text(d));
        }
    }

    // Gentler mid-layer gradient.
    {
        auto slope = [&](const Profile& p) {
            std::vector<bool> use(p.bins(), false);
            for (std::size_t i = 0; i < p.bins(); ++i)
                use[i] = p.y[i] >= kNearBedTop && p.y[i] < kMiddleTop && p.pdf[i] >= kWellSampled &&
                         std::isfinite(p.u[i]);
            const auto c = slope_weights(p.y, use);
            return c.empty() ? Estimate{} : linear_u(p, c);
        };
        compare(f5, slope(s), slope(g), false, " per d");
    }

    // Inflection near y/d = 5.
    {
        const InflectionFit fg = fit_inflection(g);
        if (!std::isfinite(fg.break_y) || !std::isfinite(fg.change.se)) {
            f6.verdict = Verdict::untestable;
            f6.reason = "Cannot be tested: too few well-sampled bins for the hinge fit.";
        } else {
            std::vector<bool> use(s.bins(), false);
            for (std::size_t i = 0; i < s.bins(); ++i)
                use[i] = s.y[i] >= 1.5 && s.pdf[i] >= kWellSampled && std::isfinite(s.u[i]);
            const auto cs = hinge_weights(s.y, use, fg.break_y);
            const Estimate es = cs.empty() ? Estimate{} : linear_u(s, cs);
            f6.group_text = fmt::format("c = {} at y_b = {:.2f}", est_text(fg.change), fg.break_y);
            f6.single_text = std::isfinite(es.value)
                                 ? fmt::format("c = {}", est_text(es))
                                 : std::string("no fit (too few bins above y_b)");
            f6.difference_text = "—";
            f6.diff = fg.change.value;
            f6.diff_se = fg.change.se;
            const bool near5 = fg.break_y >= kBreakLow && fg.break_y <= kBreakHigh;
            const double rel =
                std::fabs(fg.b) > 0 ? std::fabs(fg.change.value) / std::fabs(fg.b) : kNaN;
            const bool group_sig = fg.change.significant(kSigmas) && rel >= kMinSlopeChange;
            const bool single_flat = !std::isfinite(es.value) || !es.significant(kSigmas);
            std::string nums = fmt::format(
                "group: slope change c = {} per d at y_b = {:.2f} ({:.2f} σ, {:.0f} % of the slope "
                "below); single: {}.",
                est_text(fg.change), fg.break_y, fg.change.value / fg.change.se, 100.0 * rel,
                f6.single_text);
            if (near5 && group_sig && single_flat) {
                f6.verdict = Verdict::reproduced;
                f6.reason = nums;
            } else {
                f6.verdict = Verdict::not_reproduced;
                const std::string why =
                    !group_sig ? std::string("No clear slope change in the group's profile")
                    : !near5
                        ? fmt::format(
                              "The group's best break is at y/d = {:.2f}, outside [{:g}, {:g}]",
                              fg.break_y, kBreakLow, kBreakHigh)
                        : std::string("The single run changes slope there as well");
                f6.reason = why + ": " + nums;
            }
        }
    }
    return out;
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
