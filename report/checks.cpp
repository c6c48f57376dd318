#include "report/checks.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <functional>

#include "engine/run_file.hpp"
#include "engine/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace bedload::report {

namespace {

CheckRow row(const RunData& r, std::string check, std::string value, std::string tolerance,
             bool pass, std::string note = "") {
    CheckRow c;
    c.source = "run: " + r.role;
    c.name = r.scene_name.empty() ? r.role : r.scene_name;
    c.check = std::move(check);
    c.value = std::move(value);
    c.tolerance = std::move(tolerance);
    c.pass = pass;
    c.note = std::move(note);
    return c;
}

std::string g(double x) {
    return std::isfinite(x) ? fmt::format("{:.3g}", x) : std::string("missing");
}

}  // namespace

std::vector<CheckRow> run_checks(const RunData& r) {
    std::vector<CheckRow> out;
    out.push_back(row(r, "run completed", r.status + (r.failure.empty() ? "" : ": " + r.failure),
                      "complete", r.complete));
    const double tol = r.scene ? r.scene->run.convergence_tol : kNaN;
    out.push_back(row(r, "statistics converged (block-to-block change)", g(r.stat("last_change")),
                      fmt::format("≤ {} (run.convergence_tol)", g(tol)), r.converged,
                      r.converged ? "" : "stopped at run.t_end before converging"));
    const double nan = r.check("nan_count");
    out.push_back(row(r, "no NaN or Inf in the state", g(nan), "0", nan == 0));
    const bool collisions = r.group() && r.scene && r.scene->effects.particle_collisions;
    if (collisions) {
        const double m = r.check("max_momentum_error");
        out.push_back(row(r, "momentum conserved by every collision (max relative error)", g(m),
                          fmt::format("≤ {:g}", kMomentumTolerance),
                          std::isfinite(m) && m <= kMomentumTolerance));
        const double gains = r.check("energy_gains");
        out.push_back(row(r, "no collision creates kinetic energy (collisions that did)", g(gains),
                          "0 (beyond 1e-12 relative)", gains == 0));
        const double ov = r.check("max_overlap_over_d");
        const bool paper = r.scene->numerics.collision_timing == CollisionTiming::paper;
        const double ovtol = paper ? kOverlapTolerancePaper : kOverlapToleranceExact;
        out.push_back(row(
            r, "residual overlap at the start of a step (max, in d)", g(ov),
            fmt::format("≤ {:g} ({} timing)", ovtol, to_string(r.scene->numerics.collision_timing)),
            std::isfinite(ov) && ov <= ovtol,
            paper ? "the paper's method resolves each pair once per step, so some overlap remains"
                  : ""));
        const double stops = r.count("stops"), relaunches = r.count("relaunches");
        const double n = r.run("N");
        out.push_back(row(r, "no particle lost (stops − relaunches, i.e. waiting to relaunch)",
                          g(stops - relaunches), fmt::format("0 … N = {}", g(n)),
                          stops - relaunches >= 0 && stops - relaunches <= n));
    }
    if (r.has_stats) {
        double integral = 0;
        for (double p : r.stats.pdf) integral += std::isfinite(p) ? p * r.stats.bin_width() : 0;
        out.push_back(row(r, "∫ p dy/d = 1", fmt::format("{:.12f}", integral),
                          fmt::format("± {:g}", kPdfNormTolerance),
                          std::fabs(integral - 1.0) <= kPdfNormTolerance));
        const double over = r.stat("overflow_fraction");
        out.push_back(row(r,
                          "samples inside the statistics range (fraction above stats.max_height_d)",
                          g(over), fmt::format("≤ {:g}", kOverflowTolerance),
                          std::isfinite(over) && over <= kOverflowTolerance));
    }
    if (r.group() && r.prerun && r.has_stats) {
        const double q = r.stat("transport_rate_m2_s"), qb = r.run("mpm_rate_m2_s");
        const double ratio_u = r.stat("mean_u_m_s") / RunData::get(r.prerun_attr, "mean_u_m_s");
        const double rel = std::fabs(q / qb - ratio_u) / ratio_u;
        out.push_back(row(
            r, "transport rate consistent with N from MPM: q/q_B vs ū/ū_pre (relative difference)",
            g(rel), fmt::format("≤ {:g}", kTransportConsistency),
            std::isfinite(rel) && rel <= kTransportConsistency,
            fmt::format("q/q_B = {:.4f}, ū/ū_pre = {:.4f}", q / qb, ratio_u)));
    }
    return out;
}

namespace {

// Every dataset path of a file (recursively), and every numeric attribute of the groups
// that must not change between two runs of the same scene and seed.
void list_datasets(H5::Group grp, const std::string& prefix, std::vector<std::string>& out) {
    for (hsize_t i = 0; i < grp.getNumObjs(); ++i) {
        const std::string name = grp.getObjnameByIdx(i);
        const std::string path = prefix + "/" + name;
        const H5G_obj_t type = grp.getObjTypeByIdx(i);
        if (type == H5G_GROUP)
            list_datasets(grp.openGroup(name), path, out);
        else if (type == H5G_DATASET)
            out.push_back(path);
    }
}

std::string compare_files(const std::string& a_path, const std::string& b_path,
                          std::size_t& compared) {
    RunFileReader a(a_path), b(b_path);
    std::vector<std::string> sets;
    list_datasets(a.file().openGroup("/"), "", sets);
    compared = 0;
    for (const auto& p : sets) {
        if (p == "/scene") {
            if (a.scene_yaml() != b.scene_yaml()) return "the effective scene differs";
            ++compared;
            continue;
        }
        if (!b.has(p)) return p + " is missing from the re-run";
        if (a.shape(p) != b.shape(p)) return p + " has a different shape";
        const auto x = a.doubles(p), y = b.doubles(p);
        if (x.size() != y.size() ||
            (!x.empty() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) != 0)) {
            std::size_t k = 0;
            while (k < x.size() && std::memcmp(&x[k], &y[k], sizeof(double)) == 0) ++k;
            return fmt::format("{} differs (first at element {}: {:.17g} vs {:.17g})", p, k,
                               k < x.size() ? x[k] : 0.0, k < y.size() ? y[k] : 0.0);
        }
        ++compared;
    }
    for (const char* grp : {"/run", "/stats", "/counts", "/checks", "/prerun"}) {
        if (!a.has(grp)) continue;
        for (const auto& name : a.attr_names(grp)) {
            double va = 0, vb = 0;
            try {
                va = a.attr_double(grp, name);
            } catch (...) {  // string attributes: compared as text
                if (!b.has_attr(grp, name) || a.attr_string(grp, name) != b.attr_string(grp, name))
                    return fmt::format("{}@{} differs", grp, name);
                ++compared;
                continue;
            }
            if (!b.has_attr(grp, name))
                return fmt::format("{}@{} is missing from the re-run", grp, name);
            vb = b.attr_double(grp, name);
            if (std::memcmp(&va, &vb, sizeof va) != 0)
                return fmt::format("{}@{} differs: {:.17g} vs {:.17g}", grp, name, va, vb);
            ++compared;
        }
    }
    return {};
}

}  // namespace

DeterminismResult determinism_check(const RunData& r, const fs::path& work_dir, double limit_s) {
    DeterminismResult res;
    const std::string check = "determinism: re-run of the stored scene, 1 thread, bit for bit";
    auto skip = [&](const std::string& why) {
        res.skipped = true;
        res.row = row(r, check, "not re-run", "identical", true, why);
        return res;
    };
    if (!r.usable()) {
        res.row = row(r, check, "not re-run", "identical", false, "the run is incomplete");
        return res;
    }
    if (!r.scene) return skip("its scene does not load: " + r.scene_error);
    if (r.code_version != BEDLOAD_VERSION)
        return skip(fmt::format("written by {}, this is {}", r.code_version, BEDLOAD_VERSION));
    const double wall = r.time("wall_s");
    if (!(wall <= limit_s))
        return skip(fmt::format("the run took {:.3g} s (limit {:g} s)", wall, limit_s));
    fs::create_directories(work_dir);
    const fs::path out = work_dir / (r.role + "-rerun.h5");
    std::error_code ec;
    fs::remove(out, ec);
    const auto t0 = std::chrono::steady_clock::now();
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    omp_set_num_threads(1);
#endif
    std::string diff;
    std::size_t compared = 0;
    try {
        {
            RunFileWriter writer(out.string());
            simulate(*r.scene, &writer);
        }
        diff = compare_files(r.path, out.string(), compared);
    } catch (const H5::Exception& e) {
        diff = cat("the re-run failed: ", e.getDetailMsg());
    } catch (const std::exception& e) {
        diff = std::string("the re-run failed: ") + e.what();
    }
#ifdef _OPENMP
    omp_set_num_threads(threads);
#endif
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fs::remove(out, ec);
    fs::remove(out.string() + ".part", ec);
    if (diff.empty())
        res.row = row(r, check, fmt::format("identical ({} datasets and attributes)", compared),
                      "identical", true, fmt::format("re-run took {:.2g} s", res.wall_s));
    else
        res.row = row(r, check, "differs", "identical", false, diff);
    return res;
}

}  // namespace bedload::report
