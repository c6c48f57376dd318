# The accuracy study (docs/accuracy.md) and the hard-case suite, for `make nightly`.
#   out/study/accuracy.json (+ .csv, summary.json): bedload study accuracy, with more
#     seeds and longer runs than the one-minute default of configs/study_accuracy.yaml
#   out/checks.json: the hard-case suite's long version (10^6 steps for the long run)
# A failing check leaves out/checks.json for the report but dates it back, so that the
# next make runs the suite again instead of taking the failure as up to date.
STUDY_SET ?= --set statistics.seeds=8 --set statistics.t_end=32
HARD_CASES := $(wildcard tests/hard_cases/*.yaml)

$(OUT)/study/accuracy.json $(OUT)/study/accuracy.csv &: configs/study_accuracy.yaml configs/table1_group.yaml $(BIN)
	@mkdir -p $(@D)
	$(BIN) study accuracy $< -o $(OUT)/study $(STUDY_SET)

$(OUT)/checks.json: $(HARD_CASES) $(BIN)
	@mkdir -p $(@D)
	$(BIN) study hardcases tests/hard_cases --long -o $@ || { touch -d '1970-01-01' $@ 2>/dev/null; exit 1; }

