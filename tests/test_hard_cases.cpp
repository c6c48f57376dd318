// The hard-case suite (`bedload study hardcases`), short version: every case of
// tests/hard_cases/cases.yaml must pass all its checks. The long version runs in
// `make nightly` (out/checks.json).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "app/hard_cases.hpp"
#include "engine/simulation.hpp"
#include "test_util.hpp"

using namespace bedload;
using namespace bedload::app;
using bedload::test::cli;
using bedload::test::describe;
using bedload::test::kSource;
using bedload::test::read_text;
using bedload::test::TempDir;

namespace {

const std::string kSuite = (kSource / "tests" / "hard_cases").string();

std::vector<std::string> case_names() {
    std::vector<std::string> out;
    try {
        for (const auto& c : load_hard_cases(kSuite))
            if (!c.long_only) out.push_back(c.name);
    } catch (const std::exception& e) {
        out.push_back(std::string("unreadable: ") + e.what());
    }
    return out;
}

}  // namespace

class HardCaseSuite : public ::testing::TestWithParam<std::string> {};

TEST_P(HardCaseSuite, AllChecksPassInTheShortVersion) {
    const auto cases = load_hard_cases(kSuite);
    const auto it = std::find_if(cases.begin(), cases.end(),
                                 [&](const app::HardCase& c) { return c.name == GetParam(); });
    ASSERT_NE(it, cases.end()) << GetParam();
    const auto checks = run_hard_case(*it, false);
    ASSERT_FALSE(checks.empty());
    for (const auto& c : checks)
        EXPECT_TRUE(c.pass) << c.case_name << " " << c.check << ": "
                            << (c.text_value.empty() ? std::to_string(c.value) : c.text_value)
                            << " (tolerance "
                            << (c.text_tolerance.empty() ? std::to_string(c.tolerance)
                                                         : c.text_tolerance)
                            << ") " << c.note;
}
INSTANTIATE_TEST_SUITE_P(Cases, HardCaseSuite, ::testing::ValuesIn(case_names()),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                             std::string s = param_info.param;
                             for (auto& ch : s)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return s;
                         });

TEST(HardCases, SuiteCoversTheIssuesCases) {
    std::set<std::string> names;
    for (const auto& c : load_hard_cases(kSuite)) names.insert(c.name);
    for (const char* n : {"stiff_drag_exponential", "stiff_drag_rk45", "stiff_drag_rk4_diverges",
                          "zero_relative_velocity", "resting_on_bed", "tiny_bounces",
                          "exact_contact", "dense_bed_load", "long_run"})
        EXPECT_TRUE(names.count(n)) << n;
    for (const auto& c : load_hard_cases(kSuite))
        if (c.name == "long_run") {
            EXPECT_EQ(c.long_steps, 1'000'000u);
        }
}

TEST(HardCases, PlainRk4ReallyDivergesOnStiffDragAndSaysWhichFixToUse) {
    Scene s = load_scene_file(kSuite + "/stiff_drag.yaml", {"numerics.integrator=rk4"});
    const Derived der = derive(s);
    EXPECT_NEAR(der.stokes_relaxation_time, 4.3e-4, 0.1e-4);
    EXPECT_GT(s.numerics.dt / der.relaxation_time, 2.79) << "beyond RK4's stability limit";
    s.run.t_end = 1.0;
    try {
        simulate(s, nullptr);
        FAIL() << "rk4 did not diverge";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("diverged"), std::string::npos) << what;
        EXPECT_NE(what.find("numerics.integrator: exponential"), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos);
    }
    // The stiff-safe integrator on the same scene stays finite and near the settling speed.
    s.numerics.integrator = IntegratorKind::exponential;
    const RunOutcome out = simulate(s, nullptr);
    EXPECT_EQ(out.nan_count, 0u);
    EXPECT_GT(out.counters.bed_impacts, 0u);
}

TEST(HardCases, StraightContactsFeedTinyBouncesWhileDenseTimingLetsThemDie) {
    // Bounces at restitution 0.9 with a stop speed of 0.0064 m/s (protrusion 0.001 d).
    // Straight motion after a contact skips gravity for (1 - r_c) dt and so gains
    // g' v (1 - r_c) dt per bounce: the bounce settles near 2 g' (1 - r_c) dt / (1 - f^2)
    // ~ 0.05 m/s and never stops. Integrated (dense) motion loses (1 - f^2) each bounce.
    for (auto timing : {CollisionTiming::ordered, CollisionTiming::dense}) {
        Scene s = load_scene_file(kSuite + "/tiny_bounces.yaml",
                                  {"numerics.collision_timing=" + to_string(timing)});
        s.run.t_end = 3.0;
        const RunOutcome out = simulate(s, nullptr);
        if (timing == CollisionTiming::ordered) {
            EXPECT_EQ(out.counters.stops, 0u);
            EXPECT_GT(out.counters.bed_impacts, 100u) << "a limit cycle of ~12-step bounces";
        } else {
            EXPECT_GT(out.counters.stops, 0u);
        }
    }
}

TEST(HardCases, CliWritesTheChecksJsonAsAListOfChecks) {
    TempDir dir;
    const auto r = cli({"study", "hardcases", kSuite, "--case", "exact_contact", "--case",
                        "stiff_drag_rk4_diverges", "-o", dir / "checks.json"});
    ASSERT_EQ(r.exit_code, 0) << describe(r);
    const auto j = nlohmann::json::parse(read_text(dir / "checks.json"));
    ASSERT_TRUE(j.is_array());
    ASSERT_GE(j.size(), 8u);
    std::set<std::string> cases;
    for (const auto& row : j) {
        for (const char* k : {"case", "check", "value", "tolerance", "pass"})
            EXPECT_TRUE(row.contains(k)) << k;
        EXPECT_TRUE(row["pass"].get<bool>()) << row.dump();
        cases.insert(row["case"].get<std::string>());
    }
    EXPECT_EQ(cases, (std::set<std::string>{"exact_contact", "stiff_drag_rk4_diverges"}));
    const auto bad = cli({"study", "hardcases", kSuite, "--case", "no_such", "-o", dir / "x.json"});
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_NE(bad.err.find("no such case"), std::string::npos) << bad.err;
}

TEST(HardCases, AFailedCheckFailsTheCommandButKeepsTheJson) {
    TempDir dir;
    std::filesystem::create_directories(dir / "suite");
    std::filesystem::copy_file(kSuite + "/exact_contact.yaml", dir / "suite/exact_contact.yaml");
    bedload::test::write_text(dir / "suite/cases.yaml",
                              "cases:\n  - case: strict\n    scene: exact_contact.yaml\n"
                              "    steps: {short: 50}\n    max_collisions: 0\n");
    const auto r = cli({"study", "hardcases", dir / "suite", "-o", dir / "checks.json"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("FAIL strict collisions_at_most"), std::string::npos) << r.err;
    const auto j = nlohmann::json::parse(read_text(dir / "checks.json"));
    bool failed = false;
    for (const auto& row : j) failed = failed || !row["pass"].get<bool>();
    EXPECT_TRUE(failed);
    bedload::test::write_text(dir / "suite/cases.yaml",
                              "cases:\n  - case: strict\n    scene: exact_contact.yaml\n"
                              "    max_colisions: 0\n");
    const auto typo = cli({"study", "hardcases", dir / "suite", "-o", dir / "c.json"});
    EXPECT_NE(typo.err.find("did you mean 'cases[0].max_collisions'"), std::string::npos)
        << typo.err;
}
