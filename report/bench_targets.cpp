#include "report/bench_targets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace bedload::report {

namespace {

constexpr long long kN4 = 10000, kN5 = 100000, kN6 = 1000000;

std::string rate(double items_per_second) {
    return std::isfinite(items_per_second) ? fmt::format("{:.3g} M/s", items_per_second / 1e6)
                                           : "—";
}

std::string code(const std::string& s) {
    return "<code>" + html_escape(s) + "</code>";
}

std::string pow10(long long n) {
    int e = 0;
    long long m = n;
    while (m >= 10 && m % 10 == 0) m /= 10, ++e;
    return m == 1 && e >= 3 ? fmt::format("10<sup>{}</sup>", e) : std::to_string(n);
}

// Why a benchmark has no row: skipped with a message, or absent from the run.
std::string why_missing(const Bench& b, const std::string& base, long long n) {
    const std::string prefix = n > 0 ? fmt::format("{}/{}", base, n) : base;
    for (const auto& [name, message] : b.skipped)
        if (name.rfind(prefix, 0) == 0)
            return fmt::format("{} skipped: {}", code(name), html_escape(message));
    return fmt::format("no {}{} in this run", code(base), n > 0 ? " at N = " + pow10(n) : "");
}

struct Builder {
    const Bench& b;
    std::vector<BenchTarget> out;

    // A ratio of two rows' throughputs (or costs), with its target; a missing row leaves
    // the target unmeasured and says why.
    void ratio(std::string quantity, const BenchRow* num, const BenchRow* den,
               const std::string& num_base, long long num_n, const std::string& den_base,
               long long den_n, bool throughput, std::string target, std::optional<double> lo,
               std::optional<double> hi, std::string note = "") {
        BenchTarget t;
        t.quantity = std::move(quantity);
        t.target = std::move(target);
        t.note = std::move(note);
        if (!num || !den) {
            t.measured = "not measured";
            const std::string why =
                !num ? why_missing(b, num_base, num_n) : why_missing(b, den_base, den_n);
            t.note = t.note.empty() ? why : why + "; " + t.note;
            out.push_back(std::move(t));
            return;
        }
        t.compared = code(num->name) + " ÷ " + code(den->name);
        if (throughput) {
            t.value = num->items_per_second / den->items_per_second;
            t.measured = fmt::format("{:.3g} ({} ÷ {})", t.value, rate(num->items_per_second),
                                     rate(den->items_per_second));
        } else {
            t.value = num->ns_per_item() / den->ns_per_item();
            t.measured = fmt::format("{:.3g} ({:.3g} ns ÷ {:.3g} ns per particle-step)", t.value,
                                     num->ns_per_item(), den->ns_per_item());
        }
        if (std::isfinite(t.value) && (lo || hi))
            t.pass = (!lo || t.value >= *lo) && (!hi || t.value <= *hi);
        out.push_back(std::move(t));
    }

    // A ratio that one benchmark measured itself (Ratios/interleaved: its blocks take
    // turns, so the machine's drift cancels), read from the counter `key`.
    void counter(std::string quantity, const std::string& base, long long n, const std::string& key,
                 const std::string& num_key, const std::string& den_key, std::string target,
                 std::optional<double> lo, std::optional<double> hi = {}) {
        BenchTarget t;
        t.quantity = std::move(quantity);
        t.target = std::move(target);
        t.note =
            "measured interleaved: blocks of steps of each take turns in one benchmark, so "
            "the machine's drift cancels";
        const BenchRow* r = b.find(base, n);
        const double v = r ? r->counter(key) : kNaN;
        if (!std::isfinite(v)) {
            t.measured = "not measured";
            t.note = why_missing(b, base, n);
            out.push_back(std::move(t));
            return;
        }
        t.compared = code(r->name) + " (" + code(key) + ")";
        t.value = v;
        t.measured = fmt::format("{:.3g} ({} ÷ {})", v, rate(r->counter(num_key)),
                                 rate(r->counter(den_key)));
        if (lo || hi) t.pass = (!lo || v >= *lo) && (!hi || v <= *hi);
        out.push_back(std::move(t));
    }
};

}  // namespace

bool particle_step_family(const std::string& family) {
    for (const char* p : {"Output", "Memory", "Render", "GroupRun", "SingleRun", "Ratios"})
        if (family.rfind(p, 0) == 0) return false;
    return true;
}

std::string bare_family(const Bench& bench) {
    for (const auto& r : bench.rows)
        if (r.base.find("bare") != std::string::npos) return r.base;
    return "";
}

const BenchRow* bare_reference(const Bench& bench) {
    const std::string fam = bare_family(bench);
    if (fam.empty()) return nullptr;
    if (const BenchRow* r = bench.find(fam, kN5)) return r;
    const BenchRow* best = nullptr;
    for (const auto& r : bench.rows)
        if (r.base == fam && r.threads == 1 && (!best || r.n > best->n)) best = &r;
    return best;
}

std::vector<BenchTarget> bench_targets(const Bench& b) {
    Builder t{b, {}};
    const std::string full = "Step/full_physics", threads = "Step/full_physics_threads";
    const BenchRow* full5 = b.find(full, kN5);
    const std::string bare = bare_family(b);
    const BenchRow* bare5 = bare.empty() ? nullptr : b.find(bare, kN5);

    t.ratio(
        "Throughput at N = 10<sup>5</sup>, one core: the paper's physics against the bare "
        "RK4 kernel",
        full5, bare5, full, kN5, bare.empty() ? "Kernel/bare_rk4" : bare, kN5, true,
        fmt::format("≥ 0.36 (50 M/s at the issue's {:.0f} M/s bare kernel)", kIssueBareRate / 1e6),
        0.36, std::nullopt, "the issue's headline target, as a ratio measured in this run");
    {
        BenchTarget x;
        x.quantity =
            "Throughput at N = 10<sup>5</sup>, one core, against LAMMPS (16.6 M particle-steps/s "
            "on one core here)";
        x.target = fmt::format("≥ {:.2f} (≥ 50 M/s: 3× LAMMPS)", kTargetRate / kLammpsAnchor);
        x.note =
            "the LAMMPS figure is quoted from the issue, not measured in this run, so this "
            "ratio is not protected from the machine's noise";
        if (full5) {
            x.compared = code(full5->name) + " ÷ 16.6 M/s (quoted)";
            x.value = full5->items_per_second / kLammpsAnchor;
            x.measured = fmt::format("{:.3g} ({})", x.value, rate(full5->items_per_second));
            if (std::isfinite(x.value)) x.pass = full5->items_per_second >= kTargetRate;
        } else {
            x.measured = "not measured";
            x.note = why_missing(b, full, kN5) + "; " + x.note;
        }
        t.out.push_back(x);
    }
    const std::string interleaved = "Ratios/interleaved";
    t.counter(
        "Throughput at N = 10<sup>5</sup>, one core, against the bare kernel, interleaved "
        "with it",
        interleaved, kN5, "one_thread_to_bare", "one_thread_per_s", "bare_per_s", "≥ 0.36", 0.36);
    t.ratio("Cost per particle-step at N = 10<sup>6</sup> against N = 10<sup>4</sup> (O(N))",
            b.find(full, kN6), b.find(full, kN4), full, kN6, full, kN4, false, "≤ 1.3",
            std::nullopt, 1.3);
    t.counter(
        "Cost per particle-step at N = 10<sup>6</sup> against N = 10<sup>4</sup>, the two "
        "interleaved",
        "Ratios/scaling_1e6_to_1e4", -1, "cost_ratio", "small_per_s", "large_per_s", "≤ 1.3",
        std::nullopt, 1.3);
    t.counter(
        "Cost per particle-step at N = 10<sup>6</sup> against N = 10<sup>4</sup>, the dense flow "
        "(ten times table 1's collisions a particle), the two interleaved",
        "Ratios/scaling_1e6_to_1e4_dense", -1, "cost_ratio", "small_per_s", "large_per_s",
        "none (table 1's is the target)", std::nullopt);
    for (long long n : {kN5, kN6})
        t.ratio(fmt::format("Two OpenMP threads against one, N = {} (throughput)", pow10(n)),
                b.find(threads, n, 2), b.find(threads, n, 1), threads, n, threads, n, true, "≥ 1.7",
                1.7, std::nullopt, "bitwise identity of the two is tests/test_threads.cpp");
    for (long long n : {kN5, kN6}) {
        t.counter(fmt::format("Two OpenMP threads against one, N = {}, interleaved", pow10(n)),
                  interleaved, n, "two_threads_to_one", "two_threads_per_s", "one_thread_per_s",
                  "≥ 1.7", 1.7);
        // What the two cores gave the bare kernel in the same blocks: far from 2, the
        // cores ran at different speeds, and the engine's figure carries that.
        const BenchRow* r = b.find(interleaved, n);
        const double machine = r ? r->counter("bare_two_threads_to_one") : kNaN;
        if (std::isfinite(machine))
            t.out.back().note += fmt::format(
                "; the bare kernel, which shares nothing between the threads, ran {:.3g} times "
                "as fast on two in the same blocks",
                machine);
        // The medians of the iterations' own ratios: a few slowed blocks move them less.
        const double median = r ? r->counter("two_threads_to_one_median") : kNaN;
        const double bare_median = r ? r->counter("bare_two_threads_to_one_median") : kNaN;
        if (std::isfinite(median) && std::isfinite(bare_median))
            t.out.back().note += fmt::format(
                "; the medians of the iterations' own ratios: {:.3g} for the engine, {:.3g} for "
                "the bare kernel (the target is judged on the ratio of the sums)",
                median, bare_median);
        // How far apart the machine put the two cores (docs/bench.md, session 12).
        const double trip0 = r ? r->counter("core_round_trip_ns_before") : kNaN;
        const double trip1 = r ? r->counter("core_round_trip_ns_after") : kNaN;
        if (std::isfinite(trip0) && std::isfinite(trip1))
            t.out.back().note += fmt::format(
                "; a flag's round trip between the two cores took {:.0f} ns before and {:.0f} ns "
                "after (docs/bench.md, session 12: with the cores put hundreds of ns apart, the "
                "engine's two threads lost about a quarter of their factor there)",
                trip0, trip1);
    }
    {
        std::string others;
        for (long long n : {10LL, 100LL, 1000LL}) {
            const BenchRow *a = b.find("Step/all_pairs", n), *s = b.find(full, n);
            if (a && s)
                others += fmt::format("{}N = {}: {:.3g}", others.empty() ? "" : ", ", pow10(n),
                                      a->ns_per_item() / s->ns_per_item());
        }
        t.ratio("All-pairs detection against the sorted sweep, N = 10<sup>4</sup> (cost)",
                b.find("Step/all_pairs", kN4), b.find(full, kN4), "Step/all_pairs", kN4, full, kN4,
                false, "— (the broad phase's baseline)", std::nullopt, std::nullopt,
                others.empty() ? "" : "at " + others);
    }
    {
        BenchTarget x;
        x.quantity =
            "Memory per particle at N = 10<sup>6</sup>, trajectories aside (resident "
            "set growth over constructing and stepping an engine)";
        x.target = "&lt; 200 B";
        const BenchRow* m = b.find("Memory/full_physics", kN6);
        const double v = m ? m->counter("bytes_per_particle") : kNaN;
        if (std::isfinite(v)) {
            x.compared = code(m->name) + " (bytes_per_particle)";
            x.value = v;
            x.measured = fmt::format("{:.0f} B", v);
            x.pass = v < 200;
            const double heap = m->counter("heap_bytes_per_particle");
            if (std::isfinite(heap))
                x.note = fmt::format("heap in use: {:.0f} B per particle (mallinfo2)", heap);
        } else {
            x.measured = "not measured";
            x.note = why_missing(b, "Memory/full_physics", kN6);
        }
        t.out.push_back(x);
    }
    {
        BenchTarget x;
        x.quantity =
            "Allocations inside a step (operator new calls per step, the worst "
            "<code>Step/</code> benchmark)";
        x.target = "0";
        const BenchRow* worst = nullptr;
        for (const auto& r : b.rows)
            if (r.base.rfind("Step/", 0) == 0 && std::isfinite(r.counter("allocations_per_step")))
                if (!worst ||
                    r.counter("allocations_per_step") > worst->counter("allocations_per_step"))
                    worst = &r;
        if (worst) {
            x.value = worst->counter("allocations_per_step");
            x.compared = code(worst->name);
            x.measured = fmt::format("{:.3g} per step", x.value);
            x.pass = x.value == 0;
        } else {
            x.measured = "not measured";
            x.note = "no Step benchmark reports allocations_per_step";
        }
        t.out.push_back(x);
    }
    {
        BenchTarget x;
        x.quantity =
            "The table-1 group run to convergence, pre-run included (paper timing, one "
            "thread)";
        x.target = "&lt; 1 s";
        const BenchRow* g = b.find("GroupRun_table1/timing:0", -1);
        if (g) {
            x.compared = code(g->name);
            x.value = g->real_time_s;
            x.measured = fmt::format("{:.3g} s", g->real_time_s);
            x.pass = g->real_time_s < 1.0;
            x.note = "wall time, not a ratio: it moves with the machine's load";
        } else {
            x.measured = "not measured";
            x.note = why_missing(b, "GroupRun_table1/timing:0", -1);
        }
        t.out.push_back(x);
    }
    // Measured, without a target of their own.
    for (long long n : {kN5, kN6})
        t.ratio(fmt::format("Unsorted start (index order unrelated to x order) against a sorted "
                            "one, N = {} (cost)",
                            pow10(n)),
                b.find("Step/full_physics_shuffled", n), b.find(full, n),
                "Step/full_physics_shuffled", n, full, n, false, "—", std::nullopt, std::nullopt,
                "≈ 1: the engine sorts its storage into x order every few steps "
                "(engine/storage_order.hpp)");
    for (long long n : {kN5, kN6})
        t.counter(fmt::format("Storage sorted into x order every few steps against never, from a "
                              "shuffled start, N = {}, interleaved (throughput)",
                              pow10(n)),
                  "Ratios/storage_sort", n, "sorted_to_unsorted", "sorted_per_s", "unsorted_per_s",
                  "— (engine/storage_order.hpp)", std::nullopt);
    t.counter(
        "Dense flow: the pair sweep by offset against one place at a time, N = "
        "10<sup>5</sup>, interleaved (throughput)",
        "Ratios/sweep_by_offset", kN5, "by_offset_to_by_place", "by_offset_per_s", "by_place_per_s",
        "— (the same run; engine/scheduler.cpp)", std::nullopt);
    {
        const BenchRow* d = b.find("Step/dense", kN5);
        std::string note;
        if (d && std::isfinite(d->counter("collisions_per_step")) && full5 &&
            std::isfinite(full5->counter("collisions_per_step")))
            note = fmt::format("collisions per particle-step: {:.3g} dense, {:.3g} dilute",
                               d->counter("collisions_per_step") / kN5,
                               full5->counter("collisions_per_step") / kN5);
        t.ratio("Dense (τ* = 1, 10× the density) against dilute, N = 10<sup>5</sup> (cost)", d,
                full5, "Step/dense", kN5, full, kN5, false, "—", std::nullopt, std::nullopt, note);
    }
    t.ratio(
        "<code>ordered</code> contact timing against <code>paper</code>, N = 10<sup>5</sup> "
        "(cost)",
        b.find("Step/full_physics_ordered", kN5), full5, "Step/full_physics_ordered", kN5, full,
        kN5, false, "—", std::nullopt, std::nullopt);
    for (const char* kind : {"double", "float32"}) {
        BenchTarget x;
        const std::string fam = std::string("Output/trajectory_") + kind;
        x.quantity = fmt::format(
            "Trajectory output ({}): one frame against one step, N = 10<sup>5</sup>", kind);
        x.target = "— (stated)";
        const BenchRow* o = b.find(fam, kN5);
        const double spf = o ? o->counter("s_per_frame") : kNaN;
        if (std::isfinite(spf) && full5 && std::isfinite(full5->real_time_s)) {
            x.compared = code(o->name) + " ÷ " + code(full5->name);
            x.value = spf / full5->real_time_s;
            x.measured = fmt::format("{:.3g} ({:.3g} ms per frame)", x.value, spf * 1e3);
            const double stride = o->counter("output_stride_steps");
            const double bytes = o->counter("bytes_per_frame");
            const double raw = o->counter("raw_bytes_per_frame");
            x.note = fmt::format("{:.3g} MB per frame on disk{}{}", bytes / 1e6,
                                 std::isfinite(raw) && raw > 0
                                     ? fmt::format(" ({:.2f} of the raw size)", bytes / raw)
                                     : "",
                                 std::isfinite(stride) && stride > 0
                                     ? fmt::format("; a frame every {:.0f} steps adds {:.1f} % "
                                                   "to the run",
                                                   stride, 100 * x.value / stride)
                                     : "");
        } else {
            x.measured = "not measured";
            x.note = !o ? why_missing(b, fam, kN5) : why_missing(b, full, kN5);
        }
        t.out.push_back(x);
    }
    return t.out;
}

}  // namespace bedload::report
