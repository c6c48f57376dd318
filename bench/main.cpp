// The benchmarks run under the OpenMP wait policy bedload's own processes use, so that
// what they measure is what `bedload run` gets.
#include <benchmark/benchmark.h>

#include "engine/openmp_wait.hpp"

int main(int argc, char** argv) {
    bedload::use_short_openmp_wait(argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
