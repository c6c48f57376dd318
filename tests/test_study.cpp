// The accuracy study (docs/accuracy.md): its file format, its statistics helpers, what it
// measures about the contact timings, and `bedload study accuracy` end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "app/study.hpp"
#include "test_util.hpp"

using namespace bedload;
using namespace bedload::app;
using bedload::test::cli;
using bedload::test::describe;
using bedload::test::kSource;
using bedload::test::read_text;
using bedload::test::TempDir;
using bedload::test::write_text;

namespace {

const std::string kMinimal = "scene: table1_single.yaml\n";

std::string error_of(const std::string& text, const std::vector<std::string>& set = {}) {
    try {
        load_study_text(text, "study.yaml", (kSource / "configs").string(), set);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

}  // namespace

TEST(StudyFile, ShippedStudyParsesAndNamesAnExistingScene) {
    const StudyConfig c = load_study_file((kSource / "configs" / "study_accuracy.yaml").string());
    EXPECT_TRUE(std::filesystem::exists(c.scene_path)) << c.scene_path;
    EXPECT_GE(c.integrators.size(), 4u);
    EXPECT_GE(c.dts.size(), 3u);
    EXPECT_EQ(c.reference.integrator, IntegratorKind::rk45);
    EXPECT_EQ(c.reference.timing, CollisionTiming::dense);
    bool paper = false;
    for (double dt : c.dts) paper = paper || std::abs(dt - 0.002) < 1e-15;
    EXPECT_TRUE(paper) << "the sweep must contain the paper's dt";
}

TEST(StudyFile, UnknownKeysNameTheClosestValidKey) {
    EXPECT_NE(error_of(kMinimal + "sweep: {integrator: [rk4]}\n")
                  .find("did you mean 'sweep.integrators'"),
              std::string::npos);
    EXPECT_NE(error_of(kMinimal + "statistic: {seeds: 3}\n").find("did you mean 'statistics'"),
              std::string::npos);
}

TEST(StudyFile, BadValuesAreOneLineErrorsThatSayWhere) {
    const std::string bad_name = error_of(kMinimal + "sweep: {integrators: [rk_45]}\n");
    EXPECT_NE(bad_name.find("study.yaml:2"), std::string::npos) << bad_name;
    EXPECT_NE(bad_name.find("did you mean 'rk45'"), std::string::npos) << bad_name;
    EXPECT_NE(error_of(kMinimal + "sweep: {dt: [0.002, -1]}\n").find("out of range"),
              std::string::npos);
    EXPECT_NE(error_of(kMinimal + "statistics: {seeds: 1}\n").find("statistics.seeds"),
              std::string::npos);
    EXPECT_NE(error_of(kMinimal + "reference: {dt: 0.01}\n").find("reference.dt"),
              std::string::npos);
    EXPECT_NE(error_of(kMinimal + "hops: {count: 3}\nhops: {count: 4}\n").find("duplicate key"),
              std::string::npos);
    EXPECT_NE(error_of("study: x\n").find("'scene' is required"), std::string::npos);
    for (const std::string& e : {bad_name, error_of(kMinimal + "statistic: {seeds: 3}\n")})
        EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

TEST(StudyFile, SetOverridesStudyKeys) {
    const StudyConfig c = load_study_text(kMinimal, "study.yaml", (kSource / "configs").string(),
                                          {"statistics.seeds=7", "sweep.dt=[0.001]"});
    EXPECT_EQ(c.statistics.seeds, 7);
    ASSERT_EQ(c.dts.size(), 1u);
    EXPECT_EQ(c.dts[0], 0.001);
    EXPECT_NE(error_of(kMinimal, {"sweep.dts=[0.001]"}).find("did you mean 'sweep.dt'"),
              std::string::npos);
}

TEST(StudyMath, StudentQuantilesMatchTables) {
    EXPECT_NEAR(student_t_975(1), 12.706, 1e-3);
    EXPECT_NEAR(student_t_975(3), 3.182, 1e-3);
    EXPECT_NEAR(student_t_975(10), 2.228, 1e-3);
    EXPECT_NEAR(student_t_975(60), 2.000, 3e-3);
    EXPECT_NEAR(student_t_975(1e9), 1.960, 1e-3);
    EXPECT_GT(student_t_975(3.5), student_t_975(4));
    EXPECT_LT(student_t_975(3.5), student_t_975(3));
}

TEST(StudyMath, FittedOrderRecoversAPowerLaw) {
    const std::vector<double> dt{0.004, 0.002, 0.001, 0.0005};
    std::vector<double> err;
    for (double h : dt) err.push_back(3.0 * std::pow(h, 4));
    EXPECT_NEAR(fitted_order(dt, err), 4.0, 1e-12);
}

TEST(StudyMath, HermiteApexIsExactForAParabola) {
    // y = y0 + v0 t - g t^2 / 2 sampled at the ends of a step that contains the apex.
    const double g = 5.0, y0 = 0.01, v0 = 0.004, dt = 0.002;
    const double y1 = y0 + v0 * dt - 0.5 * g * dt * dt, v1 = v0 - g * dt;
    EXPECT_NEAR(hermite_apex(y0, v0, y1, v1, dt), y0 + v0 * v0 / (2 * g), 1e-18);
    // No apex inside: the larger end.
    EXPECT_EQ(hermite_apex(0.0, -1.0, -0.002, -1.0, dt), 0.0);
}

TEST(StudyHops, DenseTimingConvergesAtTheIntegratorsOrderStraightContactsAtFirstOrder) {
    // The position of the 6th bed contact on a fixed sequence of rebound angles, at dt and
    // dt/2, against rk45 dense at a small step. Straight motion after each contact (paper,
    // ordered) drops the acceleration for the rest of the step: first order whatever the
    // integrator. Dense timing integrates it: RK4's order shows.
    Scene hop = load_scene_file((kSource / "configs" / "table1_single.yaml").string(),
                                {"bed.model=sequence", "bed.alpha_sequence_deg=[12, 20, 8, 16]"});
    auto contact = [&](IntegratorKind k, double dt, CollisionTiming c) {
        Scene s = hop;
        s.numerics.integrator = k;
        s.numerics.dt = dt;
        s.numerics.collision_timing = c;
        s.numerics.rtol = 1e-11;
        s.numerics.atol = 1e-13;
        return run_hops(s, 6).contact_x_d.back();
    };
    const double ref = contact(IntegratorKind::rk45, 1.25e-4, CollisionTiming::dense);
    auto ratio = [&](CollisionTiming c) {
        return std::abs(contact(IntegratorKind::rk4, 0.002, c) - ref) /
               std::abs(contact(IntegratorKind::rk4, 0.001, c) - ref);
    };
    const double ordered = ratio(CollisionTiming::ordered), dense = ratio(CollisionTiming::dense);
    EXPECT_GT(ordered, 1.5);
    EXPECT_LT(ordered, 2.8) << "straight contacts: first order";
    EXPECT_GT(dense, 6.0) << "dense contacts: RK4's own order (3-4)";
}

TEST(StudyCli, WritesRowsCsvAndSummaryThatTheReportReads) {
    TempDir dir;
    write_text(
        dir / "study.yaml",
        "study: tiny\n"
        "scene: " +
            (kSource / "configs" / "table1_single.yaml").string() +
            "\n"
            "sweep: {integrators: [heun, rk4], dt: [0.004, 0.002], contact_timing: [paper]}\n"
            "reference: {integrator: rk45, dt: 0.0005, contact_timing: dense}\n"
            "hops: {count: 4}\n"
            "statistics: {seeds: 2, t_end: 3.0, spin_up: 0.5, bootstrap: 50}\n"
            "timing: {repeats: 2, t_end: 0.5}\n");
    const auto r = cli({"study", "accuracy", dir / "study.yaml", "-o", dir / "out"});
    ASSERT_EQ(r.exit_code, 0) << describe(r);
    const auto rows = nlohmann::json::parse(read_text(dir / "out/accuracy.json"));
    ASSERT_TRUE(rows.is_array());
    ASSERT_EQ(rows.size(), 4u);
    int paper = 0;
    for (const auto& row : rows) {
        for (const char* k : {"integrator", "contact_timing"}) EXPECT_TRUE(row[k].is_string()) << k;
        for (const char* k : {"dt", "wall_s_per_sim_s", "hop_position_err_d", "hop_length_err_d",
                              "hop_height_err_d", "pdf_l1", "mean_u_rel_err", "pdf_noise_floor"})
            EXPECT_TRUE(row[k].is_number()) << k;
        for (const char* k : {"pdf_l1_ci", "mean_u_rel_err_ci"}) {
            ASSERT_TRUE(row[k].is_array() && row[k].size() == 2) << k;
            EXPECT_LE(row[k][0].get<double>(), row[k][1].get<double>()) << k;
        }
        EXPECT_GT(row["wall_s_per_sim_s"].get<double>(), 0.0);
        paper += row["paper_setting"].get<bool>() ? 1 : 0;
    }
    EXPECT_EQ(paper, 1);
    // Rows in sweep order: heun 0.004, heun 0.002, rk4 0.004, rk4 0.002; halving dt helps.
    EXPECT_GT(rows[0]["hop_position_err_d"].get<double>(),
              rows[1]["hop_position_err_d"].get<double>());
    EXPECT_GT(rows[2]["hop_position_err_d"].get<double>(),
              rows[3]["hop_position_err_d"].get<double>());
    EXPECT_EQ(rows[3]["integrator"], "rk4");
    const auto csv = bedload::test::lines_of(read_text(dir / "out/accuracy.csv"));
    EXPECT_EQ(csv.size(), rows.size() + 1);
    const auto summary = nlohmann::json::parse(read_text(dir / "out/summary.json"));
    EXPECT_TRUE(summary["orders"].is_array());
    EXPECT_EQ(summary["reference"]["contact_timing"], "dense");
    EXPECT_NE(r.out.find("orders of convergence"), std::string::npos) << r.out;
}

TEST(StudyCli, HelpAndBadInput) {
    for (const char* sub : {"accuracy", "hardcases"}) {
        const auto r = cli({"study", sub, "--help"});
        EXPECT_EQ(r.exit_code, 0) << describe(r);
        EXPECT_NE(r.out.find("Usage:"), std::string::npos) << r.out;
    }
    TempDir dir;
    write_text(dir / "bad.yaml", kMinimal + "sweep: {integrators: [rk_45]}\n");
    const auto r = cli({"study", "accuracy", dir / "bad.yaml", "-o", dir / "out"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("did you mean 'rk45'"), std::string::npos) << r.err;
    EXPECT_EQ(bedload::test::lines_of(r.err).size(), 1u) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}
