// The effect fluid_coupling: the column's clear-water limit and closure, its clipping, the
// scene's checks at load, and a coupled run's balance and file.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/fluid_column.hpp"
#include "core/physics.hpp"
#include "engine/output_writer.hpp"
#include "engine/run_file.hpp"
#include "engine/simulation.hpp"
#include "runfile/fluid_data.hpp"
#include "test_util.hpp"

using namespace bedload;

namespace {

Scene coupled_group() {
    Scene s = load_scene_file(test::config("table1_group.yaml"));
    s.effects.fluid_coupling = true;
    s.run.t_end = 4.0;
    s.run.spin_up = 1.0;
    s.run.block = 1.0;
    s.run.prerun_t_end = 20.0;
    return s;
}

}  // namespace

TEST(FluidColumn, ClearWaterIsTheLogLaw) {
    const Scene s;
    const Physics p(s);
    const double d = p.d;
    FluidColumn column(p, 0.5 * d, 20.0 * d, 0.9);
    column.update(std::vector<double>(column.bins(), 0.0));  // tau_p = 0
    EXPECT_EQ(column.fluid_shear_at_bed(), column.total_stress());
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> height(column.edge(0), 25.0 * d);
    double worst = 0.0;
    for (int i = 0; i < 1000; ++i) {
        const double y = height(rng);
        const double law = p.flow.velocity(y), col = column.flow().velocity(y);
        ASSERT_GT(law, 0.0) << y;
        worst = std::max(worst, std::abs(col - law) / law);
    }
    EXPECT_LE(worst, 1e-12);
    // Below the no-slip level both are zero; in every bin, and above the column, they are
    // the same bits.
    EXPECT_EQ(column.flow().velocity(column.edge(0) - 0.1 * d), 0.0);
    for (std::size_t k = 0; k <= column.bins(); ++k)
        for (const double f : {0.0, 0.1, 0.5, 0.9}) {
            const double y = column.edge(k) + f * column.bin_width();
            EXPECT_EQ(column.flow().velocity(y), p.flow.velocity(y)) << k << " " << f;
        }
}

TEST(FluidColumn, ClosureHoldsInEveryBin) {
    const Scene s;
    const Physics p(s);
    FluidColumn column(p, 0.5 * p.d, 10.0 * p.d, 0.5);
    std::vector<double> taken(column.bins(), 0.0);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> share(0.0, 0.2);
    for (double& t : taken) t = share(rng) * column.total_stress() / double(taken.size());
    for (int i = 0; i < 5; ++i) EXPECT_EQ(column.update(taken), 0u);
    EXPECT_LE(fluid_closure_residual(column), 1e-12);
    // The grains slow the flow: below the clear-water law everywhere above the bed.
    for (std::size_t k = 1; k <= column.bins(); ++k)
        EXPECT_LT(column.flow().velocity(column.edge(k)), p.flow.velocity(column.edge(k))) << k;
    EXPECT_LT(column.fluid_shear_at_bed(), column.total_stress());
}

TEST(FluidColumn, NegativeFluidStressIsClippedCountedAndFinite) {
    const Scene s;
    const Physics p(s);
    FluidColumn column(p, 0.5 * p.d, 10.0 * p.d, 0.0);
    std::vector<double> taken(column.bins(), 0.0);
    taken[3] = 5.0 * column.total_stress();  // one bin takes five times what the flow carries
    const std::size_t clipped = column.update(taken);
    EXPECT_EQ(clipped, 4u);  // bins 0..3 (bin 3 at its middle: half of it, 2.5 rho u*^2)
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(column.fluid_stress()[k], 0.0) << k;
    for (const double u : column.edge_velocities()) EXPECT_TRUE(std::isfinite(u));
    EXPECT_EQ(column.fluid_shear_at_bed(), 0.0);
    EXPECT_LE(fluid_closure_residual(column), 1e-12);
}

TEST(FluidCouplingScene, ErrorsAtLoad) {
    const std::string base = "mode: group\nparticles: {count: 4}\ndomain: {length: 0.1}\n";
    const auto error_of = [](const std::string& text, const std::vector<std::string>& set) {
        try {
            load_scene_text(text, "scene.yaml", set);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(error_of("mode: single\n", {"effects=[drag, gravity, fluid_coupling]"})
                  .find("'fluid_coupling' needs mode: group"),
              std::string::npos);
    EXPECT_NE(error_of(base, {"effects=[drag, gravity, bed_rebound, fluid_coupling]",
                              "fluid.relaxation_s=0.005"})
                  .find("is shorter than the column's update interval"),
              std::string::npos);
    EXPECT_NE(error_of(base, {"effects=[drag, gravity, bed_rebound, fluid_coupling]",
                              "fluid.bin_width_d=0.2"})
                  .find("is finer than 'stats.bin_width_d'"),
              std::string::npos);
    EXPECT_EQ(error_of(base, {"effects=[drag, gravity, bed_rebound, fluid_coupling]"}), "");
}

TEST(FluidCouplingScene, OffLeavesTheEffectiveSceneAsBefore) {
    const Scene s;
    const std::string yaml = emit_scene(s);
    EXPECT_EQ(yaml.find("relaxation_s"), std::string::npos);
    EXPECT_EQ(yaml.find("update_steps"), std::string::npos);
    Scene on = s;
    on.mode = Mode::group;
    on.effects.fluid_coupling = true;
    on.fluid.relaxation_s = 0.2;
    EXPECT_NE(emit_scene(on).find("relaxation_s: 0.2"), std::string::npos);
    EXPECT_EQ(load_scene_text(emit_scene(on), "emitted"), on);
}

TEST(FluidCouplingRun, BalanceClosureAndFile) {
    const Scene s = coupled_group();
    const test::TempDir dir;
    const std::string path = dir / "fluid_coupled.h5";
    RunOutcome out;
    {
        OutputWriter writer(path);
        out = simulate(s, &writer);
    }
    ASSERT_TRUE(out.fluid);
    const FluidProfile& f = *out.fluid;
    ASSERT_FALSE(f.blocks.empty());
    EXPECT_GT(f.total.grain_gain, 0.0);
    EXPECT_LT(f.total.bed_shear, f.total_stress);
    RunFileReader r(path);
    const std::optional<FluidColumnData> data = read_fluid(r);
    ASSERT_TRUE(data);
    EXPECT_EQ(data->blocks, f.blocks.size());
    for (std::size_t k = 0; k < data->blocks; ++k)
        EXPECT_LE(block_closure_residual(*data, k), 1e-9) << "block " << k;
    // The grains slow the flow near the bed: the time-mean column below the log law.
    EXPECT_LT(data->velocity[2], data->log_law[2]);
    EXPECT_EQ(data->updates, std::int64_t(out.steps / std::uint64_t(s.fluid.update_steps)));
}
