// DIR/sweep.h5 and DIR/sweep.csv: one row per point (layout: docs/sweep.md).
#include <H5Cpp.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "app/sweep_summary.hpp"
#include "core/physics.hpp"
#include "core/version.hpp"
#include "runfile/writing.hpp"

namespace bedload::app {

namespace fs = std::filesystem;
namespace rw = run_writing;
using report::kNaN;

namespace {

struct Table {
    std::vector<std::string> stat_names;
    // [statistic][point][replica]
    std::vector<std::vector<std::vector<double>>> values;
    std::vector<double> tau_star, depth_over_d;
    std::vector<int> complete;
};

// The bytes a run's statistics hold (its profiles, their blocks' rows among them).
std::size_t bytes_of(const report::RunData& d) {
    std::size_t values = d.stats.y.size() * 5 + d.momentum_flux.size();
    for (const auto* rows : {&d.stats.block_pdf, &d.stats.block_u})
        for (const auto& row : *rows) values += row.size();
    return values * sizeof(double) + 4096;  // and the maps of attributes, about
}

report::RunData load_statistics(const std::string& path, const std::string& role, RunReads* reads) {
    if (reads)
        if (std::optional<report::RunData> d = reads->take(path)) {
            d->role = role;
            return std::move(*d);
        }
    return report::load_run(path, role, report::FileDigest::skip, report::RunParts::statistics);
}

Table collect(const SweepPlan& plan, const fs::path& runs, RunReads* reads) {
    Table t;
    const std::size_t P = plan.points.size(), R = std::size_t(plan.file.replicas);
    std::map<std::string, std::size_t> index;
    for (std::size_t p = 0; p < P; ++p) {
        const Scene& s = plan.points[p].replicas[0];
        t.tau_star.push_back(derive(s).tau_star);
        t.depth_over_d.push_back(s.flow.depth.value_or(kNaN) / s.sediment.diameter);
        std::optional<report::RunData> single;
        const fs::path sp = runs / (point_name(p) + "_single.h5");
        // Each run's scene is the plan's: a run file kept is one whose stored scene matches
        // it (prepare), and a run just run ran it.
        if (plan.file.single && fs::exists(sp))
            single = load_statistics(sp.string(), "single", reads);
        int complete = 0;
        for (std::size_t r = 0; r < R; ++r) {
            const fs::path rp = runs / fmt::format("{}_r{:02d}.h5", point_name(p), r);
            if (!fs::exists(rp)) continue;
            const report::RunData g = load_statistics(rp.string(), "group", reads);
            if (!g.usable()) continue;
            ++complete;
            const RunStatistics st =
                run_statistics(g, plan.points[p].replicas[r], single ? &*single : nullptr);
            for (std::size_t k = 0; k < st.names.size(); ++k) {
                auto it = index.find(st.names[k]);
                if (it == index.end()) {
                    it = index.emplace(st.names[k], t.stat_names.size()).first;
                    t.stat_names.push_back(st.names[k]);
                    t.values.emplace_back(P, std::vector<double>(R, kNaN));
                }
                t.values[it->second][p][r] = st.values[k];
            }
        }
        t.complete.push_back(complete);
    }
    return t;
}

void write_doubles(H5::Group& g, const std::string& name, const std::vector<double>& v,
                   std::size_t cols = 0) {
    hsize_t dims[2] = {cols ? v.size() / cols : v.size(), cols};
    H5::DataSpace space(cols ? 2 : 1, dims);
    g.createDataSet(name, H5::PredType::IEEE_F64LE, space, rw::dataset_plist())
        .write(v.data(), H5::PredType::NATIVE_DOUBLE);
}
void write_ints(H5::Group& g, const std::string& name, const std::vector<int>& v) {
    hsize_t dims[1] = {v.size()};
    H5::DataSpace space(1, dims);
    g.createDataSet(name, H5::PredType::STD_I32LE, space, rw::dataset_plist())
        .write(v.data(), H5::PredType::NATIVE_INT);
}
void write_strings(H5::Group& g, const std::string& name, const std::vector<std::string>& v,
                   std::size_t cols = 0) {
    std::vector<const char*> c;
    for (const auto& s : v) c.push_back(s.c_str());
    hsize_t dims[2] = {cols ? v.size() / cols : v.size(), cols};
    H5::DataSpace space(cols ? 2 : 1, dims);
    const H5::StrType t = rw::string_type();
    // The conversion buffers at the strings' own size: HDF5's default (1 MiB, zeroed on
    // every write, twice) costs more than the sweep's other writes together.
    H5::DSetMemXferPropList xfer;
    xfer.setBuffer(std::max<std::size_t>(4096, 16 * v.size()), nullptr, nullptr);
    g.createDataSet(name, t, space, rw::dataset_plist())
        .write(c.data(), t, H5::DataSpace::ALL, H5::DataSpace::ALL, xfer);
}

std::string csv_number(double x) {
    return std::isfinite(x) ? fmt::format("{}", x) : std::string();
}

void write_h5(const SweepPlan& plan, const Table& t, const std::string& path) {
    const std::size_t P = plan.points.size(), R = std::size_t(plan.file.replicas);
    H5::FileCreatPropList fcpl;
    H5Pset_obj_track_times(fcpl.getId(), false);
    H5::H5File file(path, H5F_ACC_TRUNC, fcpl);
    rw::set_attr(file, "schema", std::string("bedload-sweep/1"));
    rw::set_attr(file, "sweep", plan.file.name);
    rw::set_attr(file, "combine", to_string(plan.file.combine));
    rw::set_attr_int(file, "replicas", std::int64_t(R));
    rw::set_attr_int(file, "points", std::int64_t(P));
    rw::set_attr(file, "code_version", std::string(bedload::code_version()));
    H5::Group pts = rw::make_group(file, "points");
    std::vector<std::string> keys, runs, singles;
    std::vector<double> values;
    std::vector<int> varied;
    for (const auto& a : plan.file.axes) keys.push_back(a.key);
    for (std::size_t p = 0; p < P; ++p) {
        values.insert(values.end(), plan.points[p].values.begin(), plan.points[p].values.end());
        varied.push_back(plan.points[p].varied);
        for (std::size_t r = 0; r < R; ++r)
            runs.push_back(fmt::format("runs/{}_r{:02d}.h5", point_name(p), r));
        singles.push_back(plan.file.single ? "runs/" + point_name(p) + "_single.h5" : "");
    }
    write_strings(pts, "keys", keys);
    write_doubles(pts, "values", values, keys.size());
    write_ints(pts, "varied", varied);
    write_doubles(pts, "tau_star", t.tau_star);
    write_doubles(pts, "depth_over_d", t.depth_over_d);
    write_ints(pts, "complete_replicas", t.complete);
    write_strings(pts, "runs", runs, R);
    write_strings(pts, "single", singles);
    H5::Group stats = rw::make_group(file, "statistics");
    for (std::size_t k = 0; k < t.stat_names.size(); ++k) {
        H5::Group g = rw::make_group(stats, t.stat_names[k]);
        std::vector<double> mean, se, lo, hi, all;
        for (std::size_t p = 0; p < P; ++p) {
            const Moments m = ensemble(t.values[k][p]);
            mean.push_back(m.mean), se.push_back(m.se), lo.push_back(m.lo), hi.push_back(m.hi);
            all.insert(all.end(), t.values[k][p].begin(), t.values[k][p].end());
        }
        write_doubles(g, "mean", mean);
        write_doubles(g, "se", se);
        write_doubles(g, "ci95_low", lo);
        write_doubles(g, "ci95_high", hi);
        write_doubles(g, "replicas", all, R);
    }
}

void write_csv(const SweepPlan& plan, const Table& t, const std::string& path) {
    std::ofstream out(path);
    out << "point,varied";
    for (const auto& a : plan.file.axes) out << ',' << a.key;
    out << ",tau_star,depth_over_d,complete_replicas";
    for (const auto& n : t.stat_names)
        out << ',' << n << "_mean," << n << "_se," << n << "_ci95_low," << n << "_ci95_high";
    out << '\n';
    for (std::size_t p = 0; p < plan.points.size(); ++p) {
        const SweepPoint& pt = plan.points[p];
        out << point_name(p) << ',' << (pt.varied >= 0 ? plan.file.axes[pt.varied].key : "");
        for (double v : pt.values) out << ',' << csv_number(v);
        out << ',' << csv_number(t.tau_star[p]) << ',' << csv_number(t.depth_over_d[p]) << ','
            << t.complete[p];
        for (std::size_t k = 0; k < t.stat_names.size(); ++k) {
            const Moments m = ensemble(t.values[k][p]);
            out << ',' << csv_number(m.mean) << ',' << csv_number(m.se) << ',' << csv_number(m.lo)
                << ',' << csv_number(m.hi);
        }
        out << '\n';
    }
    if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

void RunReads::read(const std::string& path) {
    if (bytes_ >= kBudgetBytes || !fs::exists(path)) return;
    try {
        report::RunData d =
            report::load_run(path, "group", report::FileDigest::skip, report::RunParts::statistics);
        bytes_ += bytes_of(d);
        runs_[path] = std::move(d);
    } catch (const std::exception&) {  // the summary reads it again, and says why
    }
}

std::optional<report::RunData> RunReads::take(const std::string& path) {
    const auto it = runs_.find(path);
    if (it == runs_.end()) return std::nullopt;
    std::optional<report::RunData> d = std::move(it->second);
    runs_.erase(it);
    return d;
}

void write_summary(const SweepPlan& plan, const std::string& dir, RunReads* reads) {
    const Table t = collect(plan, fs::path(dir) / "runs", reads);
    const fs::path h5 = fs::path(dir) / "sweep.h5", csv = fs::path(dir) / "sweep.csv";
    H5::Exception::dontPrint();
    try {
        write_h5(plan, t, h5.string() + ".tmp");
    } catch (const H5::Exception& e) {
        throw std::runtime_error(
            fmt::format("{}: cannot write: {}", h5.string(), e.getDetailMsg()));
    }
    fs::rename(h5.string() + ".tmp", h5);
    write_csv(plan, t, csv.string() + ".tmp");
    fs::rename(csv.string() + ".tmp", csv);
}

}  // namespace bedload::app
