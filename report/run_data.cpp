#include "report/run_data.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "engine/run_file.hpp"
#include "report/util.hpp"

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

namespace {

// Every attribute of a group, numbers and strings apart.
void read_attrs(RunFileReader& r, const std::string& group, std::map<std::string, double>* nums,
                std::map<std::string, std::string>* strs) {
    if (group != "/" && !r.has(group)) return;
    for (const auto& name : r.attr_names(group)) {
        try {
            const double v = r.attr_double(group, name);
            if (nums) (*nums)[name] = v;
            continue;
        } catch (...) {  // a string attribute: H5::Exception is no std::exception
        }
        try {
            const std::string v = r.attr_string(group, name);
            if (strs) (*strs)[name] = v;
        } catch (...) {
        }
    }
}

std::vector<double> optional_doubles(RunFileReader& r, const std::string& p) {
    return r.has(p) ? r.doubles(p) : std::vector<double>{};
}

std::vector<std::vector<double>> rows(RunFileReader& r, const std::string& p) {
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

Profile read_profile(RunFileReader& r, const std::string& g, const std::string& path) {
    Profile p;
    p.y = r.doubles(g + "/y_over_d");
    p.pdf = optional_doubles(r, g + "/existence_pdf");
    p.pdf_se = optional_doubles(r, g + "/existence_pdf_stderr");
    p.u = optional_doubles(r, g + "/u_over_ustar");
    p.u_se = optional_doubles(r, g + "/u_over_ustar_stderr");
    const std::size_t b = p.y.size();
    for (auto* v : {&p.pdf, &p.pdf_se, &p.u, &p.u_se}) {
        if (v->empty()) v->assign(b, kNaN);
        if (v->size() != b)
            throw InputError(fmt::format("{}: {} has profiles of different lengths", path, g));
    }
    p.block_pdf = rows(r, g + "/blocks/existence_pdf");
    p.block_u = rows(r, g + "/blocks/u_over_ustar");
    for (const auto* blocks : {&p.block_pdf, &p.block_u})
        for (const auto& row : *blocks)
            if (row.size() != b)
                throw InputError(fmt::format("{}: {}/blocks do not match the bins", path, g));
    return p;
}

}  // namespace

RunData load_run(const std::string& path, const std::string& role) {
    RunData d;
    d.path = path;
    d.role = role;
    RunFileReader r(path);  // throws InputError: no such file / not HDF5 / not a run file
    try {
        std::map<std::string, std::string> root_str;
        read_attrs(r, "/", &d.root_num, &root_str);
        d.schema = root_str["schema"];
        d.code_version = root_str.count("code_version") ? root_str["code_version"] : "unknown";
        d.status = r.status();
        d.complete = r.complete() && d.status == "complete";
        d.failure = root_str.count("failure") ? root_str["failure"] : "";
        d.mode = root_str.count("mode") ? root_str["mode"] : "unknown";
        d.scene_name = root_str.count("scene_name") ? root_str["scene_name"] : "";
        d.converged = RunData::get(d.root_num, "converged") == 1.0;
        read_attrs(r, "/run", &d.run_num, &d.run_str);
        read_attrs(r, "/counts", &d.counts, nullptr);
        read_attrs(r, "/checks", &d.checks, nullptr);
        read_attrs(r, "/timing", &d.timing, nullptr);
        read_attrs(r, "/stats", &d.stats_attr, nullptr);
        if (r.has("/scene")) {
            d.scene_yaml = r.scene_yaml();
            try {
                d.scene = load_scene_text(d.scene_yaml, path + ":/scene");
            } catch (const std::exception& e) {
                d.scene_error = e.what();
            }
        }
        if (r.has("/stats/y_over_d") && r.has("/stats/existence_pdf")) {
            d.stats = read_profile(r, "/stats", path);
            d.has_stats = !d.stats.y.empty();
            d.collision_rate = optional_doubles(r, "/stats/collision_rate");
            d.momentum_flux = optional_doubles(r, "/stats/momentum_flux_up");
            d.hop_height = optional_doubles(r, "/stats/hops/height_over_d");
            d.hop_length = optional_doubles(r, "/stats/hops/length_over_d");
            d.hop_duration = optional_doubles(r, "/stats/hops/duration_s");
            d.hops_per_sequence = optional_doubles(r, "/stats/hops/hops_per_sequence");
            d.block_mean_u = optional_doubles(r, "/stats/blocks/mean_u");
            d.block_transport = optional_doubles(r, "/stats/blocks/transport_rate");
            d.block_collisions = optional_doubles(r, "/stats/blocks/collisions_per_second");
        }
        if (r.has("/prerun/y_over_d")) {
            d.prerun = read_profile(r, "/prerun", path);
            read_attrs(r, "/prerun", &d.prerun_attr, nullptr);
        }
    } catch (const InputError&) {
        throw;
    } catch (const H5::Exception& e) {
        throw InputError(fmt::format("{}: unreadable run file ({})", path, e.getDetailMsg()));
    } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: unreadable run file ({})", path, e.what()));
    }
    d.file_size = std::filesystem::file_size(path);
    d.sha256 = sha256_file(path);
    return d;
}

}  // namespace bedload::report
