// The vectorised inner loop (docs/performance.md). Work is cut into fixed chunks of kChunk
// particles, whatever the thread count, and each chunk into blocks of a fixed size (the
// last one padded), so every particle takes the one vector path: its bits depend neither
// on the thread split nor on its slot in the arrays, which the sort of the storage
// changes (storage_order.hpp).
#include <gtest/gtest.h>

#include "core/physics.hpp"
#include "core/simd_math.hpp"
#include "engine/integrator.hpp"
#include "engine/parallel.hpp"

using namespace bedload;

namespace {

// n copies of one set of 16 states; returns the end states.
ParticleArrays step_copies(const Scene& scene, std::size_t n) {
    const Physics p(scene);
    const Dynamics dyn = select_dynamics(scene);
    ParticleArrays s;
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double q = double(i % 16);
        s.x[i] = 0.01 * q;
        s.y[i] = scene.sediment.diameter * (0.3 + 0.45 * q);  // some below the log law's origin
        s.u[i] = 0.05 * q;
        s.v[i] = 0.02 * (q - 8.0);
    }
    EXPECT_EQ(dyn.advance(p, dyn.rk45, s, scene.numerics.dt), 0u);
    return s;
}

}  // namespace

TEST(Kernels, EveryParticleTakesTheSamePath) {
    for (auto kind : {IntegratorKind::rk4, IntegratorKind::heun, IntegratorKind::exponential}) {
        Scene scene;
        scene.numerics.integrator = kind;
        // Two full chunks, then a short one whose last block is padded.
        const std::size_t n = 2 * kChunk + 19;
        const ParticleArrays s = step_copies(scene, n);
        for (std::size_t i = 16; i < n; ++i) {
            const std::size_t k = i % 16;
            ASSERT_EQ(s.x_end[i], s.x_end[k]) << "particle " << i;
            ASSERT_EQ(s.y_end[i], s.y_end[k]) << "particle " << i;
            ASSERT_EQ(s.u_end[i], s.u_end[k]) << "particle " << i;
            ASSERT_EQ(s.v_end[i], s.v_end[k]) << "particle " << i;
        }
    }
}

TEST(Kernels, TheStepDoesNotDependOnTheThreadCount) {
    Scene scene;
    const std::size_t n = kParallelMin + 77;  // parallel, with a short last chunk
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
    const ParticleArrays one = step_copies(scene, n);
    omp_set_num_threads(2);
    const ParticleArrays two = step_copies(scene, n);
    omp_set_num_threads(threads);
    EXPECT_EQ(one.x_end, two.x_end);
    EXPECT_EQ(one.y_end, two.y_end);
    EXPECT_EQ(one.u_end, two.u_end);
    EXPECT_EQ(one.v_end, two.v_end);
}

TEST(Kernels, TheStepCallsTheVectorLogForEveryParticle) {
    // The vector log and the scalar log differ in the last bit for some inputs: find one,
    // and check that the engine's result follows the vector log (any lane of any block).
    Scene scene;
    scene.effects.gravity = false;
    scene.numerics.integrator = IntegratorKind::euler;
    const Physics p(scene);
    const Dynamics dyn = select_dynamics(scene);
    const std::size_t n = kChunk;  // one full chunk
    ParticleArrays s;
    s.resize(n);
    const double d = scene.sediment.diameter;
    for (std::size_t i = 0; i < n; ++i) s.y[i] = d * (1.0 + 0.0137 * double(i));
    ASSERT_EQ(dyn.advance(p, dyn.rk45, s, scene.numerics.dt), 0u);
    // Euler from rest: u_end = dt k U(y), with U from the log law: compare against the
    // scalar formula; some particles must differ, else this test proves nothing.
    std::size_t differ = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double U = p.flow.velocity(s.y[i]);  // scalar log here
        const double k = p.drag_quadratic * std::abs(U) + p.drag_linear;
        const double scalar = scene.numerics.dt * (k * U - k * 0.0);
        if (s.u_end[i] != scalar) ++differ;
        EXPECT_NEAR(s.u_end[i], scalar, 1e-14 * std::abs(scalar));
    }
    RecordProperty("lanes_differing_from_scalar_log", int(differ));
#if defined(__AVX2__)
    // With AVX2 or AVX-512 the vector and scalar logs are known to differ on such inputs.
    // (tests/check_vector_code.sh reads the generated code as well.)
    EXPECT_GT(differ, 0u) << "the kernel did not call the vector log";
#else
    if (differ == 0)
        GTEST_SKIP() << "the result equals the scalar log on every input: on this instruction "
                        "set the kernel runs scalar (the portable build, docs/build.md)";
#endif
}
