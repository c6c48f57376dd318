// The report's determinism check re-runs a run file's scene as a user would, with
// `bedload run RUN.h5 -o NEW.h5 --threads 1` in a child process, and says why when the
// re-run fails.
#include <gtest/gtest.h>

#include <string>

#include "report/checks.hpp"
#include "report/run_data.hpp"
#include "test_util.hpp"

using namespace bedload;
using namespace bedload::test;

namespace {

// A single-particle run of 6 s: a few blocks, quick to re-run.
report::RunData short_run(const TempDir& dir) {
    const std::string out = run_config(dir, "table1_single.yaml", "single.h5",
                                       {"run.t_end=6", "run.block=2", "run.spin_up=1"});
    return report::load_run(out, "single");
}

}  // namespace

TEST(ReportDeterminism, TheReRunByTheBinaryIsIdentical) {
    TempDir dir;
    const report::RunData run = short_run(dir);
    const auto res = report::determinism_check(run, dir.path() / "work", 60, kBinary);
    EXPECT_FALSE(res.skipped);
    EXPECT_TRUE(res.row.pass) << res.row.note;
    EXPECT_EQ(res.row.value.rfind("identical (", 0), 0u) << res.row.value;
    EXPECT_TRUE(fs::is_empty(dir.path() / "work"));  // the re-run and its log are removed
}

TEST(ReportDeterminism, ABinaryThatDoesNotStartFailsTheCheckWithTheReason) {
    TempDir dir;
    const report::RunData run = short_run(dir);
    const auto res = report::determinism_check(run, dir.path() / "work", 60, dir / "no-such");
    EXPECT_FALSE(res.row.pass);
    EXPECT_EQ(res.row.note.rfind("the re-run failed: cannot start", 0), 0u) << res.row.note;
}

TEST(ReportDeterminism, AFailingReRunFailsTheCheckWithItsExitStatus) {
    TempDir dir;
    const report::RunData run = short_run(dir);
    const auto res = report::determinism_check(run, dir.path() / "work", 60, "/bin/false");
    EXPECT_FALSE(res.row.pass);
    EXPECT_EQ(res.row.note, "the re-run failed: exit status 1");
}

TEST(ReportDeterminism, ARunFileNotNamedH5IsReRunToo) {
    TempDir dir;
    report::RunData run = short_run(dir);
    fs::copy_file(run.path, dir / "single.run");
    run = report::load_run(dir / "single.run", "single");
    const auto res = report::determinism_check(run, dir.path() / "work", 60, kBinary);
    EXPECT_FALSE(res.skipped);
    EXPECT_TRUE(res.row.pass) << res.row.note;
    EXPECT_EQ(res.row.value.rfind("identical (", 0), 0u) << res.row.value;
}
