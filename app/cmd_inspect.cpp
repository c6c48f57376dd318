// bedload inspect RUN.h5: the run file as one JSON object (layout: docs/run-file.md).
#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "app/commands.hpp"
#include "runfile/reader.hpp"

namespace bedload::app {

namespace {
using json = nlohmann::ordered_json;
namespace rs = run_schema;

json number_or_null(double x) {
    return std::isfinite(x) ? json(x) : json(nullptr);
}
json vector_or_nulls(const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(number_or_null(x));
    return a;
}

// An attribute as a JSON number (NaN and Inf as null), integer or string; null when absent.
json number(RunFileReader& r, const rs::Attribute& a) {
    return r.has(a) ? number_or_null(r.number(a)) : json(nullptr);
}
json integer(RunFileReader& r, const rs::Attribute& a) {
    return r.has(a) ? json(r.integer(a)) : json(nullptr);
}
json text(RunFileReader& r, const rs::Attribute& a) {
    return r.has(a) ? json(r.text(a)) : json(nullptr);
}

json effect_names(RunFileReader& r) {
    json effects = json::array();
    if (!r.has(rs::run::effects)) return effects;
    const std::string list = r.text(rs::run::effects);
    std::size_t start = 0;
    while (start < list.size()) {
        const auto comma = list.find(',', start);
        effects.push_back(list.substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return effects;
}

// What the run is, how it ended and how it was set up.
void add_run(RunFileReader& r, json& j) {
    namespace root = rs::root;
    namespace run = rs::run;
    j["schema"] = r.text(root::schema);
    j["code_version"] = r.text(root::code_version);
    j["complete"] = r.complete();
    j["status"] = r.status();
    if (r.has(root::failure)) j["failure"] = r.text(root::failure);
    j["converged"] = r.has(root::converged) && r.integer(root::converged) != 0;
    j["mode"] = r.has(root::mode) ? r.text(root::mode) : "unknown";
    j["scene"] = r.has(root::scene_name) ? r.text(root::scene_name) : "";
    const bool group = j["mode"] == "group";
    j["effects"] = effect_names(r);
    j["N"] = integer(r, run::N);
    j["L_m"] = group ? number(r, run::L) : json(nullptr);
    j["dt_s"] = number(r, run::dt);
    j["seed"] = integer(r, run::seed);
    j["integrator"] = text(r, run::integrator);
    j["collision_timing"] = text(r, run::collision_timing);
    j["t_end_s"] = number(r, run::t_end);
    j["steps"] = r.has(run::steps) ? integer(r, run::steps) : integer(r, root::steps_written);
    namespace c = rs::counts;
    j["counts"] = {{"bed_impacts", integer(r, c::bed_impacts)},
                   {"particle_collisions", integer(r, c::particle_collisions)},
                   {"stops", integer(r, c::stops)},
                   {"elastic_fallbacks", integer(r, c::elastic_fallbacks)},
                   {"relaunches", integer(r, c::relaunches)},
                   {"relaunch_waits", integer(r, c::relaunch_waits)}};
}

json stats_json(RunFileReader& r, bool group) {
    namespace st = rs::stats;
    json stats;
    if (r.has(st::profile.y_over_d)) {
        stats["y_over_d"] = vector_or_nulls(r.doubles(st::profile.y_over_d));
        stats["existence_pdf"] = vector_or_nulls(r.doubles(st::profile.existence_pdf));
        stats["u_over_ustar"] = vector_or_nulls(r.doubles(st::profile.u_over_ustar));
    } else {
        stats["y_over_d"] = json::array();
        stats["existence_pdf"] = json::array();
        stats["u_over_ustar"] = json::array();
    }
    stats["mean_u_over_ustar"] = number(r, st::mean_u_over_ustar);
    stats["mean_u_m_s"] = number(r, st::mean_u);
    stats["mean_hop_height_over_d"] = number(r, st::mean_hop_height);
    stats["mean_hop_length_over_d"] = number(r, st::mean_hop_length);
    stats["mean_hop_duration_s"] = number(r, st::mean_hop_duration);
    stats["hops"] = integer(r, st::hops);
    stats["hops_per_sequence"] = number(r, st::hops_per_sequence);
    stats["transport_rate_m2_s"] = group ? number(r, st::transport_rate) : json(nullptr);
    stats["mpm_rate_m2_s"] = group ? number(r, rs::run::mpm_rate) : json(nullptr);
    stats["collisions_per_second"] = group ? number(r, st::collisions_per_second) : json(nullptr);
    stats["blocks"] = integer(r, st::blocks);
    stats["duration_s"] = number(r, st::duration);
    return stats;
}

}  // namespace

json inspect_json(const std::string& path) {
    RunFileReader r(path);
    json j;
    add_run(r, j);
    j["stats"] = stats_json(r, j["mode"] == "group");
    namespace c = rs::checks;
    j["checks"] = {{"nan_count", integer(r, c::nan_count)},
                   {"max_overlap_over_d", number(r, c::max_overlap)},
                   {"max_momentum_error", number(r, c::max_momentum_error)},
                   {"energy_gains", integer(r, c::energy_gains)},
                   {"max_relative_energy_gain", number(r, c::max_relative_energy_gain)}};
    json timing = json::object();
    if (r.has(rs::kTiming))
        for (const auto& name : r.attr_names(rs::kTiming))
            timing[name] = number_or_null(r.attr_double(rs::kTiming.path, name));
    j["timing"] = timing;
    return j;
}

void register_inspect(CLI::App& app) {
    auto path = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("inspect", "Print a run file as JSON");
    cmd->add_option("run", *path, "RUN.h5 (or RUN.h5.part)")->required();
    cmd->callback([path]() { std::cout << inspect_json(*path).dump(2) << "\n"; });
}

}  // namespace bedload::app
