# GCC's AddressSanitizer and UndefinedBehaviorSanitizer (docs/build.md).
#
#   make test-sanitize   the fast tier, the reliability cases and the hard cases, built with
#                        -fsanitize=address,undefined -fno-sanitize-recover=all in $(SANITIZE_BUILD)
#   make nightly         also runs every test under them (nightly-sanitize)
#
# Left out, because a sanitizer changes what they measure: the generated-code tests (they read
# the vector code the compiler emits, which instrumentation changes), the timing test (a wall
# clock bound on a refused run), the output-cost test (predicted time shares: instrumentation
# slows our code, not libhdf5) and the memory test (peak RSS against the prediction: ASan's
# shadow and quarantine are RSS); docs/build.md says why. Leaks are suppressed by library
# name only: tests/sanitize/lsan.supp.
SANITIZE_BUILD ?= build-sanitize
SANITIZE_EXCLUDED := ^(GeneratedCode\.VectorLoopsStayVector|GeneratedCode\.EveryOmpSimdLoopIsVectorised|Kernels\.TheStepCallsTheVectorLogForEveryParticle|CliOutput\.UnwritablePathFailsBeforeTheRunStarts|Reliability\.memory_prediction_matches_rss|Reliability\.validate_predicts_output_cost)$$
SANITIZE_SELECTED := ^(Reliability\.|HardCases\.|Cases/HardCaseSuite\.)
# Every report ends the process that made it; leaks are reported at exit. The ranks that
# mpirun starts unwind allocation stacks in full (fast_unwind_on_malloc=0, passed on by
# OpenMPI's mca_base_env_list): the fast unwinder stops at the first frame of a library
# built without frame pointers, and a leak of OpenMPI's would show no library to suppress
# by; OpenMPI keeps its components loaded to the end, so that their frames have a
# library's name. (Everywhere, the full unwinding would make the tests half as fast again.)
SANITIZE_ASAN := detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
SANITIZE_ENV := ASAN_OPTIONS=$(SANITIZE_ASAN) \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$(abspath tests/sanitize/lsan.supp):print_suppressions=0 \
  OMPI_MCA_mca_base_env_list=ASAN_OPTIONS=$(SANITIZE_ASAN):fast_unwind_on_malloc=0 \
  OMPI_MCA_mca_base_component_disable_dlclose=1

.PHONY: test-sanitize nightly-sanitize sanitize-build

$(SANITIZE_BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBEDLOAD_ARCH=$(ARCH) \
	  -DBEDLOAD_SANITIZE=ON -DBEDLOAD_COMPARE_BUILD_DIR=$(abspath $(COMPARE_BUILD)) >/dev/null

sanitize-build: $(SANITIZE_BUILD)/CMakeCache.txt
	@set -o pipefail; cmake --build $(SANITIZE_BUILD) -j$(JOBS) \
	  --target bedload bedload_tests bedload_arch_tests bedload_fuzz_replay 2>&1 | { grep -v -E '$(BUILD_NOISE)' || true; }

test-sanitize: sanitize-build
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j$(JOBS) -L fast -E '$(SANITIZE_EXCLUDED)'
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j$(JOBS) -L slow -R '$(SANITIZE_SELECTED)' \
	  -E '$(SANITIZE_EXCLUDED)'

nightly-sanitize: $(SANITIZE_BUILD)/CMakeCache.txt compare-cli
	@set -o pipefail; cmake --build $(SANITIZE_BUILD) -j$(JOBS) 2>&1 | { grep -v -E '$(BUILD_NOISE)' || true; }
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j$(JOBS) -E '$(SANITIZE_EXCLUDED)'
