// The numbers the report states: estimates with block uncertainties, the tests of the
// paper's findings (docs/report.md), hop statistics and the published comparisons.
#pragma once
#include <string>
#include <vector>

#include "report/run_data.hpp"

namespace bedload::report {

// A value with its standard error, and where the error came from.
struct Estimate {
    double value = kNaN, se = kNaN;
    std::string method;  // "blocks (K)", "bins", or "" when unknown
    bool significant(double sigmas = 2.0) const {
        return std::isfinite(value) && std::isfinite(se) && std::fabs(value) > sigmas * se;
    }
};
Estimate difference(const Estimate& a, const Estimate& b);

// Linear functionals sum_i c_i x_i of a profile's pdf or u/u*. The error is the spread of
// the same functional over the statistics blocks when the profile has blocks (it keeps the
// correlation between bins), otherwise the bins' standard errors added in quadrature.
Estimate linear_pdf(const Profile& p, const std::vector<double>& c);
Estimate linear_u(const Profile& p, const std::vector<double>& c);

// Layers of the findings' tests, in y/d of the particle centre.
inline constexpr double kNearBedTop = 2.0;    // near-bed: centre below 2 d
inline constexpr double kMiddleTop = 5.0;     // middle: 2 d to 5 d; the paper's inflection is at 5
inline constexpr double kWellSampled = 0.01;  // a bin enters a velocity fit when p >= this
inline constexpr double kBreakLow = 4.0, kBreakHigh = 6.0;  // "near y/d = 5"
inline constexpr double kMinSlopeChange = 0.2;  // an inflection changes the gradient by >= 20 %
inline constexpr double kSigmas = 2.0;          // a difference counts when beyond 2 standard errors

// Least-squares coefficient vectors: the fitted slope of u against y over bins `use`,
// and, for a hinge fit u = a + b y + c max(0, y - y_b), the coefficient c.
std::vector<double> slope_weights(const std::vector<double>& y, const std::vector<bool>& use);
std::vector<double> hinge_weights(const std::vector<double>& y, const std::vector<bool>& use,
                                  double yb, double* rss_out = nullptr,
                                  const std::vector<double>* u = nullptr);

enum class Verdict { reproduced, not_reproduced, untestable };
std::string to_string(Verdict v);

struct Finding {
    std::string id, claim, test;  // the paper's claim, and how it is tested here
    std::string single_text, group_text, difference_text;
    Verdict verdict = Verdict::untestable;
    std::string reason;  // one line: why, with the numbers
    double diff = kNaN, diff_se = kNaN;
};

// The inputs of the findings: the single-particle profile, the group profile, and the
// hop maxima and mean velocities when known.
struct FindingInputs {
    const Profile* single = nullptr;
    const Profile* group = nullptr;
    std::string single_problem, group_problem;           // why one is missing
    double single_max_hop = kNaN, group_max_hop = kNaN;  // hop heights over d
    Estimate single_mean_u, group_mean_u;                // mean u / u*
};

struct InflectionFit {
    double break_y = kNaN;        // y/d of the best hinge
    Estimate change;              // slope change c at that hinge
    double lo = kNaN, hi = kNaN;  // fitted range
    double a = kNaN, b = kNaN;    // u = a + b y + c max(0, y - yb) on the cumulative profile
};
InflectionFit fit_inflection(const Profile& p);

// The paper's six findings tested on the two profiles (the table of tests: report/findings.cpp).
std::vector<Finding> evaluate_findings(const FindingInputs& in);

// Hop-distribution summaries.
struct Distribution {
    std::size_t n = 0;
    double mean = kNaN, sd = kNaN, median = kNaN, p10 = kNaN, p90 = kNaN, max = kNaN;
};
Distribution describe(std::vector<double> v);

// A normalised histogram (density) on common edges.
struct Histogram {
    std::vector<double> edges;  // B + 1
    std::vector<double> density;
};
std::vector<double> common_edges(const std::vector<const std::vector<double>*>& samples, int bins,
                                 bool integer_bins = false);
Histogram histogram(const std::vector<double>& v, const std::vector<double>& edges);

// Mean and standard error of a block series (NaN entries skipped).
Estimate block_mean(const std::vector<double>& blocks);

// Published formulas (each cited in the report).
double fernandez_luque_van_beek(double u_star, double u_star_c);  // u_p = 11.5 (u* - 0.7 u*c)
double critical_u_star(double tau_c, double s, double d);         // sqrt(tau*c (s-1) g d)

}  // namespace bedload::report
