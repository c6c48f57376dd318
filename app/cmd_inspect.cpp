// bedload inspect RUN.h5: the run file as one JSON object (its keys: README.md).
#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "app/commands.hpp"
#include "engine/run_file.hpp"

namespace bedload::app {

namespace {
using json = nlohmann::ordered_json;

json number_or_null(double x) {
    return std::isfinite(x) ? json(x) : json(nullptr);
}
json vector_or_nulls(const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(number_or_null(x));
    return a;
}
}  // namespace

json inspect_json(const std::string& path) {
    RunFileReader r(path);
    json j;
    j["schema"] = r.attr_string("/", "schema");
    j["code_version"] = r.attr_string("/", "code_version");
    j["complete"] = r.complete();
    j["status"] = r.status();
    if (r.has_attr("/", "failure")) j["failure"] = r.attr_string("/", "failure");
    j["converged"] = r.has_attr("/", "converged") && r.attr_int("/", "converged") != 0;
    j["mode"] = r.has_attr("/", "mode") ? r.attr_string("/", "mode") : "unknown";
    j["scene"] = r.has_attr("/", "scene_name") ? r.attr_string("/", "scene_name") : "";
    const bool group = j["mode"] == "group";
    json effects = json::array();
    if (r.has_attr("/run", "effects")) {
        const std::string list = r.attr_string("/run", "effects");
        std::size_t start = 0;
        while (start < list.size()) {
            const auto comma = list.find(',', start);
            effects.push_back(list.substr(start, comma - start));
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
    }
    j["effects"] = effects;
    auto run_double = [&](const char* name) {
        return r.has_attr("/run", name) ? number_or_null(r.attr_double("/run", name))
                                        : json(nullptr);
    };
    j["N"] = r.has_attr("/run", "N") ? json(r.attr_int("/run", "N")) : json(nullptr);
    j["L_m"] = group ? run_double("L_m") : json(nullptr);
    j["dt_s"] = run_double("dt_s");
    j["seed"] = r.has_attr("/run", "seed") ? json(r.attr_int("/run", "seed")) : json(nullptr);
    j["integrator"] = r.has_attr("/run", "integrator") ? json(r.attr_string("/run", "integrator"))
                                                       : json(nullptr);
    j["collision_timing"] = r.has_attr("/run", "collision_timing")
                                ? json(r.attr_string("/run", "collision_timing"))
                                : json(nullptr);
    j["t_end_s"] = run_double("t_end_s");
    j["steps"] = r.has_attr("/run", "steps")        ? json(r.attr_int("/run", "steps"))
                 : r.has_attr("/", "steps_written") ? json(r.attr_int("/", "steps_written"))
                                                    : json(nullptr);
    auto count = [&](const char* name) {
        return r.has_attr("/counts", name) ? json(r.attr_int("/counts", name)) : json(nullptr);
    };
    j["counts"] = {{"bed_impacts", count("bed_impacts")},
                   {"particle_collisions", count("particle_collisions")},
                   {"stops", count("stops")},
                   {"elastic_fallbacks", count("elastic_fallbacks")},
                   {"relaunches", count("relaunches")},
                   {"relaunch_waits", count("relaunch_waits")}};
    json stats;
    auto stat = [&](const char* name) {
        return r.has_attr("/stats", name) ? number_or_null(r.attr_double("/stats", name))
                                          : json(nullptr);
    };
    if (r.has("/stats/y_over_d")) {
        stats["y_over_d"] = vector_or_nulls(r.doubles("/stats/y_over_d"));
        stats["existence_pdf"] = vector_or_nulls(r.doubles("/stats/existence_pdf"));
        stats["u_over_ustar"] = vector_or_nulls(r.doubles("/stats/u_over_ustar"));
    } else {
        stats["y_over_d"] = json::array();
        stats["existence_pdf"] = json::array();
        stats["u_over_ustar"] = json::array();
    }
    stats["mean_u_over_ustar"] = stat("mean_u_over_ustar");
    stats["mean_u_m_s"] = stat("mean_u_m_s");
    stats["mean_hop_height_over_d"] = stat("mean_hop_height_over_d");
    stats["mean_hop_length_over_d"] = stat("mean_hop_length_over_d");
    stats["mean_hop_duration_s"] = stat("mean_hop_duration_s");
    stats["hops"] =
        r.has_attr("/stats", "hops") ? json(r.attr_int("/stats", "hops")) : json(nullptr);
    stats["hops_per_sequence"] = stat("hops_per_sequence");
    stats["transport_rate_m2_s"] = group ? stat("transport_rate_m2_s") : json(nullptr);
    stats["mpm_rate_m2_s"] = group ? run_double("mpm_rate_m2_s") : json(nullptr);
    stats["collisions_per_second"] = group ? stat("collisions_per_second") : json(nullptr);
    stats["blocks"] =
        r.has_attr("/stats", "blocks") ? json(r.attr_int("/stats", "blocks")) : json(nullptr);
    stats["duration_s"] = stat("duration_s");
    j["stats"] = stats;
    auto check = [&](const char* name, bool integer) {
        if (!r.has_attr("/checks", name)) return json(nullptr);
        return integer ? json(r.attr_int("/checks", name))
                       : number_or_null(r.attr_double("/checks", name));
    };
    j["checks"] = {{"nan_count", check("nan_count", true)},
                   {"max_overlap_over_d", check("max_overlap_over_d", false)},
                   {"max_momentum_error", check("max_momentum_error", false)},
                   {"energy_gains", check("energy_gains", true)},
                   {"max_relative_energy_gain", check("max_relative_energy_gain", false)}};
    json timing = json::object();
    if (r.has("/timing"))
        for (const auto& name : r.attr_names("/timing"))
            timing[name] = number_or_null(r.attr_double("/timing", name));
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
