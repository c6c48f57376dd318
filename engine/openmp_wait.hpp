// How long an OpenMP thread that waits (at a barrier, for the next parallel region) spins
// before it sleeps.
//
// A run's simulation threads share the cores with its writer thread (output_writer.hpp),
// and a sweep's runs share them with each other. libgomp's default spin is 300000 pauses,
// milliseconds on these machines: longer than most of a step's serial parts, so a
// waiting simulation thread keeps the core the writer thread needs, and when the writer
// runs anyway, the other simulation thread spins at the next barrier until it is done.
// A spin of kOpenmpSpinCount pauses (tens of microseconds) still covers the hand-offs
// between a step's stages and gives the core away on longer waits. `make bench` measures
// it: Run/default_outputs/100000's output shares on every core, under bedload's setting.
#pragma once

namespace bedload {

inline constexpr const char* kOpenmpSpinCount = "1000";

// libgomp reads its settings from the environment once, before main runs. So, unless
// the user has chosen (OMP_WAIT_POLICY or GOMP_SPINCOUNT is set), this sets
// GOMP_SPINCOUNT and executes the program again, with the same arguments; the new
// process finds the variable set and returns. If the program cannot be executed again,
// it goes on with libgomp's default. A process that only starts others (`computes`
// false: a sweep, whose runs are child processes) sets the variable for them and is not
// executed again.
void use_short_openmp_wait(char** argv, bool computes = true);

}  // namespace bedload
