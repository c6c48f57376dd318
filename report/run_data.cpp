#include "report/run_data.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "report/util.hpp"
#include "runfile/reader.hpp"

namespace bedload::report {

double Profile::top() const {
    const double w = bin_width();
    for (std::size_t i = pdf.size(); i-- > 0;)
        if (pdf[i] > 0) return y[i] + 0.5 * w;
    return 0;
}

std::string RunData::problem() const {
    if (!complete) {
        std::string s = fmt::format("incomplete run (status: {})", status);
        if (!failure.empty()) s += ": " + failure;
        return s;
    }
    if (!has_stats) return "the run file holds no statistics";
    return {};
}

double RunData::value(const run_schema::Attribute& a) const {
    namespace rs = run_schema;
    const std::string object = a.object;
    const std::map<std::string, double>* numbers = object == rs::kRun.path      ? &run_num
                                                   : object == rs::kStats.path  ? &stats_attr
                                                   : object == rs::kCounts.path ? &counts
                                                   : object == rs::kChecks.path ? &checks
                                                   : object == rs::kTiming.path ? &timing
                                                   : object == rs::kPrerun.path ? &prerun_attr
                                                   : object == rs::kPickup.path ? &pickup_attr
                                                   : object == rs::kFluid.path  ? &fluid_attr
                                                   : object == rs::kRoot.path   ? &root_num
                                                                                : nullptr;
    return numbers ? get(*numbers, a.name) : kNaN;
}

namespace {

namespace rs = run_schema;

// Every attribute of a group, numbers and strings apart.
void read_attrs(RunFileReader& r, const rs::Group& group, std::map<std::string, double>* nums,
                std::map<std::string, std::string>* strs) {
    RunFileReader::Attributes a = r.attributes(group);
    if (nums) *nums = std::move(a.numbers);
    if (strs) *strs = std::move(a.texts);
}

std::vector<double> optional_doubles(RunFileReader& r, const rs::Dataset& p) {
    return r.has(p) ? r.doubles(p) : std::vector<double>{};
}

std::vector<std::vector<double>> rows(RunFileReader& r, const rs::Dataset& p) {
    std::vector<std::vector<double>> out;
    if (!r.has(p)) return out;
    const auto shape = r.shape(p);
    if (shape.size() != 2 || shape[0] == 0 || shape[1] == 0) return out;
    const auto flat = r.doubles(p);
    for (std::size_t k = 0; k < shape[0]; ++k)
        out.emplace_back(flat.begin() + std::ptrdiff_t(k * shape[1]),
                         flat.begin() + std::ptrdiff_t((k + 1) * shape[1]));
    return out;
}

// The profile `d` of the group `g`, with the blocks' profiles `blocks` when given.
Profile read_profile(RunFileReader& r, const rs::Group& g, const rs::Profile& d,
                     const rs::Dataset* block_pdf, const rs::Dataset* block_u) {
    const std::string& path = r.path();
    Profile p;
    p.y = r.doubles(d.y_over_d);
    p.pdf = optional_doubles(r, d.existence_pdf);
    p.pdf_se = optional_doubles(r, d.existence_pdf_stderr);
    p.u = optional_doubles(r, d.u_over_ustar);
    p.u_se = optional_doubles(r, d.u_over_ustar_stderr);
    const std::size_t b = p.y.size();
    for (auto* v : {&p.pdf, &p.pdf_se, &p.u, &p.u_se}) {
        if (v->empty()) v->assign(b, kNaN);
        if (v->size() != b)
            throw InputError(fmt::format("{}: {} has profiles of different lengths", path, g.path));
    }
    if (block_pdf) p.block_pdf = rows(r, *block_pdf);
    if (block_u) p.block_u = rows(r, *block_u);
    for (const auto* blocks : {&p.block_pdf, &p.block_u})
        for (const auto& row : *blocks)
            if (row.size() != b)
                throw InputError(fmt::format("{}: {}/blocks do not match the bins", path, g.path));
    return p;
}

// The root's attributes: what the run is and how it ended.
void read_root(RunFileReader& r, RunData& d) {
    namespace root = rs::root;
    std::map<std::string, std::string> text;
    read_attrs(r, rs::kRoot, &d.root_num, &text);
    const auto get = [&](const rs::Attribute& a, const char* otherwise) {
        return text.count(a.name) ? text[a.name] : std::string(otherwise);
    };
    d.schema = get(root::schema, "");
    d.code_version = get(root::code_version, "unknown");
    d.status = r.status();
    d.complete = r.complete() && d.status == "complete";
    d.failure = get(root::failure, "");
    d.mode = get(root::mode, "unknown");
    d.scene_name = get(root::scene_name, "");
    d.converged = RunData::get(d.root_num, root::converged.name) == 1.0;
}

// The cumulative statistics and the collisional momentum flux.
void read_stats(RunFileReader& r, RunData& d) {
    namespace st = rs::stats;
    namespace sb = rs::stats_blocks;
    if (!r.has(st::profile.y_over_d) || !r.has(st::profile.existence_pdf)) return;
    d.stats = read_profile(r, rs::kStats, st::profile, &sb::existence_pdf, &sb::u_over_ustar);
    d.has_stats = !d.stats.y.empty();
    d.momentum_flux = optional_doubles(r, st::momentum_flux_up);
}

// The rest of /stats: the collision rate, the hops and the blocks' values.
void read_stats_detail(RunFileReader& r, RunData& d) {
    namespace st = rs::stats;
    namespace sb = rs::stats_blocks;
    namespace sh = rs::stats_hops;
    if (!r.has(st::profile.y_over_d) || !r.has(st::profile.existence_pdf)) return;
    d.collision_rate = optional_doubles(r, st::collision_rate);
    d.hop_height = optional_doubles(r, sh::height_over_d);
    d.hop_length = optional_doubles(r, sh::length_over_d);
    d.hop_duration = optional_doubles(r, sh::duration);
    d.hops_per_sequence = optional_doubles(r, sh::hops_per_sequence);
    d.block_mean_u = optional_doubles(r, sb::mean_u);
    d.block_transport = optional_doubles(r, sb::transport_rate);
    d.block_collisions = optional_doubles(r, sb::collisions_per_second);
}

void read_statistics(RunFileReader& r, RunData& d) {
    read_root(r, d);
    read_attrs(r, rs::kRun, &d.run_num, &d.run_str);
    read_attrs(r, rs::kStats, &d.stats_attr, nullptr);
    read_attrs(r, rs::kPickup, &d.pickup_attr, nullptr);
    read_attrs(r, rs::kFluid, &d.fluid_attr, nullptr);
    read_stats(r, d);
}

void read_run(RunFileReader& r, RunData& d) {
    read_statistics(r, d);
    read_attrs(r, rs::kCounts, &d.counts, nullptr);
    read_attrs(r, rs::kChecks, &d.checks, nullptr);
    read_attrs(r, rs::kTiming, &d.timing, nullptr);
    if (r.has(rs::kScene)) {
        d.scene_yaml = r.scene_yaml();
        try {
            d.scene = load_scene_text(d.scene_yaml, d.path + ":" + rs::kScene.path);
        } catch (const std::exception& e) {
            d.scene_error = e.what();
        }
    }
    read_stats_detail(r, d);
    if (r.has(rs::prerun::profile.y_over_d)) {
        d.prerun = read_profile(r, rs::kPrerun, rs::prerun::profile, nullptr, nullptr);
        read_attrs(r, rs::kPrerun, &d.prerun_attr, nullptr);
    }
    d.fluid = read_fluid(r);
}

}  // namespace

RunData load_run(const std::string& path, const std::string& role, FileDigest digest,
                 RunParts parts) {
    RunData d;
    d.path = path;
    d.role = role;
    RunFileReader r(path);  // throws InputError: no such file / not HDF5 / not a run file
    try {
        if (parts == RunParts::all)
            read_run(r, d);
        else
            read_statistics(r, d);
    } catch (const InputError&) {
        throw;
    } catch (const H5::Exception& e) {
        throw InputError(fmt::format("{}: unreadable run file ({})", path, e.getDetailMsg()));
    } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: unreadable run file ({})", path, e.what()));
    }
    d.file_size = std::filesystem::file_size(path);
    if (digest == FileDigest::compute) d.sha256 = sha256_file(path);
    return d;
}

}  // namespace bedload::report
