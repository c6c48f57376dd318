// The paper's findings from its figs. 7-8 as a table of tests (docs/report.md): each row says
// what the paper reports, how it is tested here, and the test on the two runs' profiles.
#include <fmt/format.h>

#include "report/analysis.hpp"

namespace bedload::report {

namespace {

// The coefficients of P(lo <= y/d < hi): the bin width inside the layer, 0 outside.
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

// What a test reads: the two profiles, and the hop maxima and mean velocities.
struct TestInputs {
    const Profile& single;
    const Profile& group;
    const FindingInputs& in;
};

// The verdict on group − single: reproduced when it has the expected sign beyond kSigmas
// standard errors.
void compare(Finding& f, const Estimate& es, const Estimate& eg, bool want_higher,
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
    const double z = d.se > 0 ? d.value / d.se : (d.value == 0 ? 0.0 : std::copysign(1e9, d.value));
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
}

void test_near_bed(Finding& f, const TestInputs& t) {
    compare(f, linear_pdf(t.single, layer(t.single, 0, kNearBedTop)),
            linear_pdf(t.group, layer(t.group, 0, kNearBedTop)), true, "");
}

void test_mid_layer(Finding& f, const TestInputs& t) {
    compare(f, linear_pdf(t.single, layer(t.single, kNearBedTop, kMiddleTop)),
            linear_pdf(t.group, layer(t.group, kNearBedTop, kMiddleTop)), false, "");
}

// The group's time above the single run's reach.
void test_above_max(Finding& f, const TestInputs& t) {
    const Profile& g = t.group;
    const double top = t.single.top();
    std::vector<double> c(g.bins(), 0.0);
    for (std::size_t i = 0; i < g.bins(); ++i)
        if (g.y[i] - 0.5 * g.bin_width() >= top - 1e-9) c[i] = g.bin_width();
    const Estimate eg = linear_pdf(g, c);
    f.single_text = fmt::format("0 (reaches y/d = {:.2f})", top);
    f.group_text = est_text(eg);
    f.difference_text = est_text(eg);
    f.diff = eg.value;
    f.diff_se = eg.se;
    std::string hops;
    if (std::isfinite(t.in.single_max_hop) && std::isfinite(t.in.group_max_hop))
        hops = fmt::format(" Highest hop: {:.2f} d with collisions, {:.2f} d without.",
                           t.in.group_max_hop, t.in.single_max_hop);
    if (!std::isfinite(eg.value)) {
        f.verdict = Verdict::untestable;
        f.reason = "Cannot be tested.";
    } else if (eg.value > 0 && (eg.significant(kSigmas) || (eg.se == 0 && eg.value > 0))) {
        f.verdict = Verdict::reproduced;
        f.reason =
            fmt::format("{:.3g} of the group's time is spent above y/d = {:.2f} ({:.2f} σ).{}",
                        eg.value, top, eg.se > 0 ? eg.value / eg.se : 0.0, hops);
    } else {
        f.verdict = Verdict::not_reproduced;
        f.reason =
            fmt::format("The group's density above y/d = {:.2f} is {} (not beyond {:g} σ).{}", top,
                        est_text(eg), kSigmas, hops);
    }
}

// The group-weighted mean velocity difference at equal heights.
void test_slower(Finding& f, const TestInputs& t) {
    const Profile& g = t.group;
    const Profile& s = t.single;
    auto well_sampled = [&](std::size_t i) {
        return g.pdf[i] >= kWellSampled && s.pdf[i] >= kWellSampled && std::isfinite(g.u[i]) &&
               std::isfinite(s.u[i]);
    };
    std::vector<double> cg(g.bins(), 0.0), cs(s.bins(), 0.0);
    double total = 0;
    for (std::size_t i = 0; i < g.bins(); ++i)
        if (well_sampled(i)) total += g.pdf[i];
    for (std::size_t i = 0; i < g.bins() && total > 0; ++i)
        if (well_sampled(i)) cg[i] = cs[i] = g.pdf[i] / total;
    compare(f, linear_u(s, cs), linear_u(g, cg), false, " u*");
    const Estimate& mean_g = t.in.group_mean_u;
    const Estimate& mean_s = t.in.single_mean_u;
    if (std::isfinite(mean_g.value) && std::isfinite(mean_s.value))
        f.reason += fmt::format(
            " Over all heights, the mean u/u* is {} with collisions and {} without "
            "(difference {}).",
            est_text(mean_g), est_text(mean_s), est_text(difference(mean_g, mean_s)));
}

// The least-squares slope of u/u* over the well-sampled bins of the middle layer.
Estimate mid_layer_slope(const Profile& p) {
    std::vector<bool> use(p.bins(), false);
    for (std::size_t i = 0; i < p.bins(); ++i)
        use[i] = p.y[i] >= kNearBedTop && p.y[i] < kMiddleTop && p.pdf[i] >= kWellSampled &&
                 std::isfinite(p.u[i]);
    const auto c = slope_weights(p.y, use);
    return c.empty() ? Estimate{} : linear_u(p, c);
}

void test_gentler(Finding& f, const TestInputs& t) {
    compare(f, mid_layer_slope(t.single), mid_layer_slope(t.group), false, " per d");
}

// The verdict on the group's hinge fit against the single run's slope change at its break.
void judge_inflection(Finding& f, const InflectionFit& fg, const Estimate& es) {
    const bool near5 = fg.break_y >= kBreakLow && fg.break_y <= kBreakHigh;
    const double rel = std::fabs(fg.b) > 0 ? std::fabs(fg.change.value) / std::fabs(fg.b) : kNaN;
    const bool group_sig = fg.change.significant(kSigmas) && rel >= kMinSlopeChange;
    const bool single_flat = !std::isfinite(es.value) || !es.significant(kSigmas);
    const std::string nums = fmt::format(
        "group: slope change c = {} per d at y_b = {:.2f} ({:.2f} σ, {:.0f} % of the slope "
        "below); single: {}.",
        est_text(fg.change), fg.break_y, fg.change.value / fg.change.se, 100.0 * rel,
        f.single_text);
    if (near5 && group_sig && single_flat) {
        f.verdict = Verdict::reproduced;
        f.reason = nums;
        return;
    }
    f.verdict = Verdict::not_reproduced;
    const std::string why =
        !group_sig ? std::string("No clear slope change in the group's profile")
        : !near5   ? fmt::format("The group's best break is at y/d = {:.2f}, outside [{:g}, {:g}]",
                                 fg.break_y, kBreakLow, kBreakHigh)
                   : std::string("The single run changes slope there as well");
    f.reason = why + ": " + nums;
}

// The inflection near y/d = 5.
void test_inflection(Finding& f, const TestInputs& t) {
    const InflectionFit fg = fit_inflection(t.group);
    if (!std::isfinite(fg.break_y) || !std::isfinite(fg.change.se)) {
        f.verdict = Verdict::untestable;
        f.reason = "Cannot be tested: too few well-sampled bins for the hinge fit.";
        return;
    }
    const Profile& s = t.single;
    std::vector<bool> use(s.bins(), false);
    for (std::size_t i = 0; i < s.bins(); ++i)
        use[i] = s.y[i] >= 1.5 && s.pdf[i] >= kWellSampled && std::isfinite(s.u[i]);
    const auto cs = hinge_weights(s.y, use, fg.break_y);
    const Estimate es = cs.empty() ? Estimate{} : linear_u(s, cs);
    f.group_text = fmt::format("c = {} at y_b = {:.2f}", est_text(fg.change), fg.break_y);
    f.single_text = std::isfinite(es.value) ? fmt::format("c = {}", est_text(es))
                                            : std::string("no fit (too few bins above y_b)");
    f.difference_text = "—";
    f.diff = fg.change.value;
    f.diff_se = fg.change.se;
    judge_inflection(f, fg, es);
}

// One finding of the paper: its id, the claim, how it is tested here, and the test.
struct FindingTest {
    const char* id;
    const char* claim;
    std::string (*test_text)();
    void (*test)(Finding&, const TestInputs&);
};

const FindingTest kFindingTests[] = {
    {"near-bed", "Collisions raise the existence density near the bed (fig. 7).",
     [] {
         return fmt::format(
             "P(y/d < {:g}) = ∫ p dy/d over the near-bed layer; reproduced when "
             "group − single > {:g} σ.",
             kNearBedTop, kSigmas);
     },
     test_near_bed},
    {"mid-layer", "Collisions lower the existence density in the middle of the layer (fig. 7).",
     [] {
         return fmt::format("P({:g} ≤ y/d < {:g}); reproduced when group − single < −{:g} σ.",
                            kNearBedTop, kMiddleTop, kSigmas);
     },
     test_mid_layer},
    {"above-max",
     "Collisions carry some particles above the height a single particle reaches (fig. 7).",
     [] {
         return fmt::format(
             "P(y/d > top of the single run's highest occupied bin) in the group run; "
             "reproduced when > {:g} σ above zero.",
             kSigmas);
     },
     test_above_max},
    {"slower", "With collisions the particles are slower (fig. 8).",
     [] {
         return fmt::format(
             "Mean of u/u*(group) − u/u*(single) over the bins with p ≥ {:g} in both, "
             "weighted by the group's p; reproduced when < −{:g} σ.",
             kWellSampled, kSigmas);
     },
     test_slower},
    {"gentler", "With collisions the velocity gradient is gentler in the middle (fig. 8).",
     [] {
         return fmt::format(
             "Least-squares slope d(u/u*)/d(y/d) over the well-sampled bins in "
             "{:g} ≤ y/d < {:g}; reproduced when group − single < −{:g} σ.",
             kNearBedTop, kMiddleTop, kSigmas);
     },
     test_gentler},
    {"inflection", "With collisions the velocity profile has an inflection near y/d ≈ 5 (fig. 8).",
     [] {
         return fmt::format(
             "Hinge fit u/u* = a + b y/d + c max(0, y/d − y_b) over the well-sampled bins "
             "above y/d = 1.5, y_b chosen by least squares in [3, 7]; reproduced when "
             "y_b ∈ [{:g}, {:g}], |c| > {:g} σ and |c| ≥ {:g} |b| for the group, and the "
             "single run's c at the same y_b is within {:g} σ of zero.",
             kBreakLow, kBreakHigh, kSigmas, kMinSlopeChange, kSigmas);
     },
     test_inflection},
};

}  // namespace

std::vector<Finding> evaluate_findings(const FindingInputs& in) {
    std::vector<Finding> out;
    for (const FindingTest& t : kFindingTests) {
        Finding f;
        f.id = t.id;
        f.claim = t.claim;
        f.test = t.test_text();
        out.push_back(f);
    }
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
    const TestInputs inputs{*in.single, *in.group, in};
    for (std::size_t k = 0; k < out.size(); ++k) kFindingTests[k].test(out[k], inputs);
    return out;
}

}  // namespace bedload::report
