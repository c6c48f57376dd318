// The accuracy study's output: accuracy.json and accuracy.csv (one row per point) and
// summary.json with its text (the reference, the orders of convergence, the cheapest
// point within 1 % and the paper's setting).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/json_file.hpp"
#include "app/study.hpp"

namespace bedload::app {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

Json row_json(const StudyRow& r, const StudyResult& res) {
    Json j;
    j["integrator"] = to_string(r.integrator);
    j["dt"] = r.dt;
    j["contact_timing"] = to_string(r.timing);
    j["paper_setting"] = r.paper_setting;
    j["hop_position_err_d"] = r.hop_position_err_d;
    j["pdf_l1"] = r.pdf_l1;
    j["pdf_l1_ci"] = {r.pdf_l1_lo, r.pdf_l1_hi};
    j["mean_u_rel_err"] = r.mean_u_rel_err;
    j["mean_u_rel_err_ci"] = {r.mean_u_err_lo, r.mean_u_err_hi};
    j["hop_length_err_d"] = r.hop_length_err_d;
    j["hop_height_err_d"] = r.hop_height_err_d;
    j["pdf_noise_floor"] = r.pdf_noise_floor;
    j["mean_u_rel_diff"] = r.mean_u_rel_diff;
    j["mean_u_m_s"] = r.mean_u;
    j["within_1pct"] = r.within_1pct;
    j["wall_s_per_sim_s"] = r.wall_s_per_sim_s;
    j["cpu_s_per_sim_s"] = r.cpu_s_per_sim_s;
    j["seeds"] = res.config.statistics.seeds;
    j["sim_s_per_seed"] = res.config.statistics.t_end - res.config.statistics.spin_up;
    j["hops"] = res.config.hops.count;
    j["timing_repeats"] = res.config.timing.repeats;
    return j;
}

const StudyRow* find_row(const StudyResult& res, IntegratorKind k, double dt, CollisionTiming c) {
    for (const auto& r : res.rows)
        if (!r.failure && r.integrator == k && r.timing == c && std::abs(r.dt - dt) < 1e-12 * dt)
            return &r;
    return nullptr;
}

std::string csv_text(const StudyResult& res) {
    std::ostringstream csv;
    csv << "integrator,dt,contact_timing,paper_setting,hop_position_err_d,pdf_l1,pdf_l1_ci_lo,"
           "pdf_l1_ci_hi,mean_u_rel_err,mean_u_rel_err_ci_lo,mean_u_rel_err_ci_hi,"
           "hop_length_err_d,hop_height_err_d,pdf_noise_floor,mean_u_rel_diff,mean_u_m_s,"
           "within_1pct,wall_s_per_sim_s,cpu_s_per_sim_s\n";
    for (const auto& r : res.rows) {
        if (r.failure) continue;
        csv << fmt::format(
            "{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},"
            "{:.6g},{:.6g},{:.6g},{:.6g},{},{:.6g},{:.6g}\n",
            to_string(r.integrator), r.dt, to_string(r.timing), r.paper_setting,
            r.hop_position_err_d, r.pdf_l1, r.pdf_l1_lo, r.pdf_l1_hi, r.mean_u_rel_err,
            r.mean_u_err_lo, r.mean_u_err_hi, r.hop_length_err_d, r.hop_height_err_d,
            r.pdf_noise_floor, r.mean_u_rel_diff, r.mean_u, r.within_1pct, r.wall_s_per_sim_s,
            r.cpu_s_per_sim_s);
    }
    return csv.str();
}

// The reference and its own error, in the summary and its text.
void summarize_reference(const StudyResult& res, Json& sum, std::ostream& text) {
    const auto& cfg = res.config;
    sum["reference"] = {{"integrator", to_string(cfg.reference.integrator)},
                        {"dt", cfg.reference.dt},
                        {"contact_timing", to_string(cfg.reference.timing)},
                        {"rtol", cfg.reference.rtol},
                        {"atol", cfg.reference.atol},
                        {"mean_u_m_s", res.reference_mean_u},
                        {"self_hop_position_err_d", res.reference_hop_position_err_d},
                        {"self_hop_length_err_d", res.reference_hop_length_err_d},
                        {"self_hop_height_err_d", res.reference_hop_height_err_d},
                        {"pdf_noise_floor_self", res.reference_pdf_noise_floor}};
    text << fmt::format("accuracy study '{}' on '{}' ({} mode, N = {}): {} points in {:.1f} s\n",
                        cfg.name, res.base_scene, res.mode, res.n, res.rows.size(),
                        res.wall_seconds);
    text << fmt::format(
        "reference {}: mean u = {:.5g} m/s; its own error (vs 2 dt): "
        "position {:.2g} d, length {:.2g} d, height {:.2g} d\n",
        setting(cfg.reference.integrator, cfg.reference.dt, cfg.reference.timing),
        res.reference_mean_u, res.reference_hop_position_err_d, res.reference_hop_length_err_d,
        res.reference_hop_height_err_d);
}

void summarize_orders_and_failures(const StudyResult& res, Json& sum, std::ostream& text) {
    Json orders = Json::array();
    text << "orders of convergence (slope of log error against log dt):\n";
    for (const auto& o : res.orders) {
        orders.push_back({{"integrator", to_string(o.integrator)},
                          {"contact_timing", to_string(o.timing)},
                          {"metric", o.metric},
                          {"order", o.order},
                          {"points", o.points}});
        text << fmt::format("  {:<12} {:<8} {:<20} {:5.2f} ({} points)\n", to_string(o.integrator),
                            to_string(o.timing), o.metric, o.order, o.points);
    }
    sum["orders"] = orders;
    Json failed = Json::array();
    for (const auto& r : res.rows)
        if (r.failure) {
            failed.push_back({{"integrator", to_string(r.integrator)},
                              {"dt", r.dt},
                              {"contact_timing", to_string(r.timing)},
                              {"failure", *r.failure}});
            text << fmt::format("failed: {}: {}\n", setting(r.integrator, r.dt, r.timing),
                                *r.failure);
        }
    sum["failed"] = failed;
}

std::string describe(const StudyRow& r) {
    return fmt::format(
        "{}: {:.3g} s/s wall, mean u {:+.2f} % (95 % CI of |err| {:.2f}-{:.2f} %), pdf L1 "
        "{:.3g} (CI {:.3g}-{:.3g}, noise floor {:.3g}), K-th contact {:.2g} d",
        setting(r.integrator, r.dt, r.timing), r.wall_s_per_sim_s, 100 * r.mean_u_rel_diff,
        100 * r.mean_u_err_lo, 100 * r.mean_u_err_hi, r.pdf_l1, r.pdf_l1_lo, r.pdf_l1_hi,
        r.pdf_noise_floor, r.hop_position_err_d);
}

// The cheapest point within 1 % of the reference statistics, and the paper's setting
// against half and double its dt.
void summarize_choices(const StudyResult& res, Json& sum, std::ostream& text) {
    const StudyRow* cheapest = nullptr;
    for (const auto& r : res.rows)
        if (!r.failure && r.within_1pct &&
            (!cheapest || r.wall_s_per_sim_s < cheapest->wall_s_per_sim_s))
            cheapest = &r;
    if (cheapest) {
        sum["cheapest_within_1pct"] = row_json(*cheapest, res);
        text << "cheapest within 1 % of the reference statistics: " << describe(*cheapest) << "\n";
    } else {
        sum["cheapest_within_1pct"] = nullptr;
        text << "no point is within 1 % of the reference statistics\n";
    }
    const StudyRow* paper = find_row(res, IntegratorKind::rk4, 0.002, CollisionTiming::paper);
    if (paper) {
        Json pj = row_json(*paper, res);
        text << "the paper's setting " << describe(*paper) << "\n";
        for (double f : {0.5, 2.0}) {
            const StudyRow* o =
                find_row(res, IntegratorKind::rk4, 0.002 * f, CollisionTiming::paper);
            if (!o) continue;
            const std::string key = f < 1 ? "vs_half_dt" : "vs_double_dt";
            pj[key] = {
                {"cost_ratio", paper->wall_s_per_sim_s / o->wall_s_per_sim_s},
                {"hop_position_err_ratio", paper->hop_position_err_d / o->hop_position_err_d},
                {"mean_u_rel_err_ratio", paper->mean_u_rel_err / o->mean_u_rel_err}};
            text << fmt::format(
                "  against dt = {:g} s: {:.2f}x the cost, {:.2f}x the K-th contact "
                "error\n",
                0.002 * f, paper->wall_s_per_sim_s / o->wall_s_per_sim_s,
                paper->hop_position_err_d / o->hop_position_err_d);
        }
        if (cheapest)
            pj["vs_cheapest_within_1pct"] = {
                {"cost_ratio", paper->wall_s_per_sim_s / cheapest->wall_s_per_sim_s}};
        sum["paper_setting"] = pj;
    } else {
        sum["paper_setting"] = nullptr;
    }
}

}  // namespace

std::string write_study(const StudyResult& res, const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw InputError(
            fmt::format("{}: cannot create the output directory: {}", dir, ec.message()));
    Json rows = Json::array();
    for (const auto& r : res.rows)
        if (!r.failure) rows.push_back(row_json(r, res));
    if (rows.empty()) throw std::runtime_error("every point of the study failed; nothing to write");
    Json sum;
    sum["study"] = res.config.name;
    sum["scene"] = res.base_scene;
    sum["mode"] = res.mode;
    sum["N"] = res.n;
    sum["L_m"] = res.length ? Json(*res.length) : Json();
    std::ostringstream text;
    summarize_reference(res, sum, text);
    summarize_orders_and_failures(res, sum, text);
    summarize_choices(res, sum, text);
    auto write = [&](const std::string& name, const std::string& body) {
        write_atomically((fs::path(dir) / name).string(), body);
    };
    write("accuracy.json", json_text(rows));
    write("accuracy.csv", csv_text(res));
    write("summary.json", json_text(sum));
    return text.str();
}

}  // namespace bedload::app
