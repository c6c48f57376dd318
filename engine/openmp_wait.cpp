#include "engine/openmp_wait.hpp"

#include <unistd.h>

#include <cstdlib>

namespace bedload {

void use_short_openmp_wait(char** argv, bool computes) {
    if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
    if (setenv("GOMP_SPINCOUNT", kOpenmpSpinCount, 1) != 0 || !computes) return;
    execv("/proc/self/exe", argv);  // returns only if it failed
    unsetenv("GOMP_SPINCOUNT");
}

}  // namespace bedload
