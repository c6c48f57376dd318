// Results do not depend on the instruction set beyond stated tolerances (docs/build.md). This
// build's CLI and the other instruction set's CLI (native against portable = x86-64-v2; built in
// its own tree by the ArchCompare setup test, or by `make test`) run the same short scenes, and
// their run files are compared.
//
// The two builds differ in the last bits from the first step: -march=native contracts a*b+c
// into FMA, and libmvec's vector log/exp differ between AVX-512 and SSE (within 4 ulp). The
// saltation is chaotic: each bed impact and collision amplifies a difference, a near-grazing
// one by 10^2-10^3 at once. Measured on these scenes (the test records it, per 0.1 s, as the
// property max_velocity_difference_per_0.1s): ~1e-14 m/s up to 0.3 s, 2e-10 m/s at 0.5 s,
// 1e-8..1e-7 m/s at 1 s; 1e-5 m after 2 s. Hence:
//  - trajectories over the first kHorizon = 0.3 s: |dx|, |dy| <= 1e-9 m (2.5e-7 d) and
//    |du|, |dv| <= 1e-8 m/s: a margin of about 10^5 for the chaos, while physics that
//    differs between the builds (an ISA-dependent branch, a dropped force, a different
//    contact) shows at once, at 1e-4 m/s or more within a few steps;
//  - the whole 0.6 s run's statistics: event counts within 2 (a grazing contact may flip),
//    mean velocity within 1e-5 relative (its statistical error is ~10^-2), and p(y/d) within
//    an L1 distance of 1e-3 (a few of the ~4000 samples may change bin).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/scene.hpp"
#include "engine/rng.hpp"
#include "runfile/reader.hpp"
#include "tests/test_util.hpp"

namespace fs = std::filesystem;
using namespace bedload;

namespace {

const std::string kThis = BEDLOAD_BINARY;           // this build's CLI
const std::string kOther = BEDLOAD_COMPARE_BINARY;  // the other instruction set's CLI
const std::string kThisArch = BEDLOAD_ARCH_NAME, kOtherArch = BEDLOAD_COMPARE_ARCH;

constexpr double kHorizon = 0.3;       // [s] of trajectories compared tightly
constexpr double kPosTol = 1e-9;       // [m]
constexpr double kVelTol = 1e-8;       // [m/s]
constexpr double kMeanURelTol = 1e-5;  // relative
constexpr long kCountTol = 2;          // events
constexpr double kPdfL1Tol = 1e-3;
constexpr double kD = 0.004;
constexpr int kN = 16;  // two table-1 slabs: 8 particles per 0.2123 m

// The table-1 group physics with explicit initial states: no pre-run, a fixed N, 0.6 s.
std::string scene_yaml(const std::string& integrator, const std::string& timing) {
    const double length = kN / (8 / 0.2123);
    std::string y = "scene: arch-compare\nmode: group\n";
    y += "flow: {u_star: 0.116, tau_star: 0.16}\n";
    y += "effects: [drag, added_mass, gravity, bed_rebound, stopping, particle_collisions, "
         "periodic_x]\n";
    y +=
        "numerics: {integrator: " + integrator + ", dt: 0.002, collision_timing: " + timing + "}\n";
    y += "run: {t_end: 0.6, spin_up: 0.1, block: 0.25, min_blocks: 2, seed: 1, output_stride: 1}\n";
    char line[200];
    std::snprintf(line, sizeof line, "domain: {length: %.17g}\nparticles:\n  initial:\n", length);
    y += line;
    for (int i = 0; i < kN; ++i) {
        const auto r = [&](std::uint64_t j) {
            return random_at(3, StreamDomain::placement, std::uint64_t(i), j);
        };
        std::snprintf(line, sizeof line, "    - {x: %.17g, y: %.17g, u: %.17g, v: %.17g}\n",
                      length * (i + 0.5) / kN, kD * (0.6 + 5.4 * r(0)), 0.5 + 0.6 * r(1),
                      -0.3 + 0.6 * r(2));
        y += line;
    }
    return y;
}

void run(const std::string& binary, const fs::path& scene, const fs::path& out) {
    const std::string cmd = "'" + binary + "' run '" + scene.string() + "' -o '" + out.string() +
                            "' --threads 1 >/dev/null 2>'" + out.string() + ".err'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

struct Setup {
    const char *integrator, *timing;
};
void PrintTo(const Setup& s, std::ostream* os) {
    *os << s.integrator << ", " << s.timing;
}

class ArchCompare : public ::testing::TestWithParam<Setup> {};

TEST_P(ArchCompare, ShortRunAgreesWithinTolerance) {
    ASSERT_TRUE(fs::exists(kOther))
        << "the " << kOtherArch << " CLI " << kOther
        << " is missing: `make test` builds it (or the ArchCompare.BuildOtherCli setup test)";
    const auto [integrator, timing] = GetParam();
    const test::TempDir dir;
    const fs::path scene = dir.path() / "scene.yaml";
    std::ofstream(scene) << scene_yaml(integrator, timing);
    const fs::path a = dir.path() / (kThisArch + ".h5"), b = dir.path() / (kOtherArch + ".h5");
    run(kThis, scene, a);
    run(kOther, scene, b);
    if (HasFatalFailure()) return;
    RunFileReader ra(a.string()), rb(b.string());
    const double length = ra.attr_double("/run", "L_m");

    // Trajectories over the horizon.
    const Trajectories ta = ra.trajectories(0.0, kHorizon), tb = rb.trajectories(0.0, kHorizon);
    ASSERT_EQ(ta.frames(), tb.frames());
    ASSERT_EQ(ta.count(), std::size_t(kN));
    ASSERT_GE(ta.frames(), 150u);
    double dpos = 0, dvel = 0;
    for (std::size_t k = 0; k < ta.x.size(); ++k) {
        double dx = std::fabs(ta.x[k] - tb.x[k]);
        dx = std::min(dx, length - dx);  // periodic: a wrap in one build only is no difference
        dpos = std::max({dpos, dx, std::fabs(ta.y[k] - tb.y[k])});
        dvel = std::max({dvel, std::fabs(ta.u[k] - tb.u[k]), std::fabs(ta.v[k] - tb.v[k])});
    }
    EXPECT_LE(dpos, kPosTol) << "largest position difference over t <= " << kHorizon << " s";
    EXPECT_LE(dvel, kVelTol) << "largest velocity difference over t <= " << kHorizon << " s";
    RecordProperty("max_position_difference_m", fmt::format("{:.3g}", dpos));
    RecordProperty("max_velocity_difference_m_s", fmt::format("{:.3g}", dvel));

    // The growth of the difference over the whole run, for the record (not checked).
    {
        const Trajectories fa = ra.trajectories(), fb = rb.trajectories();
        std::string growth;
        double window = 0;
        std::size_t next = 1;
        for (std::size_t f = 0; f < fa.frames() && f < fb.frames(); ++f) {
            for (std::size_t i = 0; i < std::size_t(kN); ++i) {
                const std::size_t k = f * std::size_t(kN) + i;
                window =
                    std::max({window, std::fabs(fa.u[k] - fb.u[k]), std::fabs(fa.v[k] - fb.v[k])});
            }
            if (fa.t[f] >= 0.1 * double(next) - 1e-9) {
                growth += fmt::format("{}{:.2g}", growth.empty() ? "" : " ", window);
                window = 0;
                ++next;
            }
        }
        RecordProperty("max_velocity_difference_per_0.1s", growth);
    }

    // The whole run's statistics.
    for (const char* c : {"bed_impacts", "particle_collisions", "stops", "relaunches"})
        EXPECT_LE(std::labs(long(ra.attr_int("/counts", c) - rb.attr_int("/counts", c))), kCountTol)
            << c << ": " << ra.attr_int("/counts", c) << " vs " << rb.attr_int("/counts", c);
    EXPECT_GT(ra.attr_int("/counts", "bed_impacts"), 50);
    const double ua = ra.attr_double("/stats", "mean_u_m_s"),
                 ub = rb.attr_double("/stats", "mean_u_m_s");
    EXPECT_LE(std::fabs(ua - ub), kMeanURelTol * std::fabs(ua)) << ua << " vs " << ub;
    const auto pa = ra.doubles("/stats/existence_pdf"), pb = rb.doubles("/stats/existence_pdf");
    const auto ya = ra.doubles("/stats/y_over_d");
    ASSERT_EQ(pa.size(), pb.size());
    const double width = ya.size() > 1 ? ya[1] - ya[0] : 1.0;
    double l1 = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) l1 += std::fabs(pa[i] - pb[i]) * width;
    EXPECT_LE(l1, kPdfL1Tol) << "L1 distance of p(y/d)";
}

std::string scene_name(const ::testing::TestParamInfo<Setup>& p) {
    return fmt::format("{}_{}", p.param.integrator, p.param.timing);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ArchCompare,
                         ::testing::Values(Setup{"rk4", "paper"}, Setup{"rk4", "ordered"},
                                           Setup{"exponential", "paper"}),
                         scene_name);

}  // namespace
