// STUDY.yaml: the accuracy study's file, read by the strict YAML module.
#include <fmt/format.h>

#include <filesystem>

#include "app/study.hpp"
#include "core/scene_keys.hpp"
#include "core/strict_yaml.hpp"

namespace bedload::app {

namespace fs = std::filesystem;

namespace {

template <class Enum>
Enum enum_of(const std::string& word) {
    const auto& words = words_of(Enum{});
    return Enum(std::find(words.begin(), words.end(), word) - words.begin());
}

template <class Enum>
std::vector<Enum> enums_of(const std::vector<std::string>& words) {
    std::vector<Enum> out;
    for (const auto& w : words) out.push_back(enum_of<Enum>(w));
    return out;
}

void read_sweep(StrictMap& top, StudyConfig& c) {
    StrictMap s = top.child("sweep");
    const auto& integrators = words_of(IntegratorKind{});
    const auto& timings = words_of(CollisionTiming{});
    c.integrators = enums_of<IntegratorKind>(
        s.words("integrators", {"euler", "heun", "rk4", "rk45"}, integrators));
    c.dts = s.nonempty_numbers("dt", {0.004, 0.002, 0.001}, open_closed(0.0, 0.1));
    c.timings = enums_of<CollisionTiming>(s.words("contact_timing", {"paper", "ordered"}, timings));
    s.finish();
}

void read_reference(StrictMap& top, StudyConfig::Reference& r) {
    StrictMap s = top.child("reference");
    r.integrator = enum_of<IntegratorKind>(
        s.word("integrator", to_string(r.integrator), words_of(IntegratorKind{})));
    r.dt = s.number("dt", r.dt, open_closed(0.0, 0.1));
    r.timing = enum_of<CollisionTiming>(
        s.word("contact_timing", to_string(r.timing), words_of(CollisionTiming{})));
    r.rtol = s.number("rtol", r.rtol, open_closed(0.0, 1.0));
    r.atol = s.number("atol", r.atol, open_closed(0.0, 1.0));
    s.finish();
}

void read_measures(StrictMap& top, StudyConfig& c) {
    {
        StrictMap s = top.child("hops");
        c.hops.count = int(s.integer("count", c.hops.count, {1, 10000}));
        c.hops.alpha_sequence_deg = s.nonempty_numbers(
            "alpha_sequence_deg", c.hops.alpha_sequence_deg, open_closed(-90.0, 90.0));
        s.finish();
    }
    {
        StrictMap s = top.child("statistics");
        auto& st = c.statistics;
        st.seeds = int(s.integer("seeds", st.seeds, {2, 100000}));
        st.t_end = s.number("t_end", st.t_end, open_closed(0.0, 1e7));
        st.spin_up = s.number("spin_up", st.spin_up, closed(0.0, 1e7));
        st.bootstrap = int(s.integer("bootstrap", st.bootstrap, {10, 1000000}));
        if (st.spin_up >= st.t_end)
            s.fail_at(s.raw("spin_up"), "spin_up", "must be shorter than 'statistics.t_end'");
        s.finish();
    }
    {
        StrictMap s = top.child("timing");
        c.timing.repeats = int(s.integer("repeats", c.timing.repeats, {1, 1000}));
        c.timing.t_end = s.number("t_end", c.timing.t_end, open_closed(0.0, 1e6));
        s.finish();
    }
}

}  // namespace

StudyConfig load_study_text(const std::string& text, const std::string& origin,
                            const std::string& base_dir,
                            const std::vector<std::string>& overrides) {
    const YamlOrigin where{origin, Wording::app, {}};
    YAML::Node root = load_yaml(text, origin);
    reject_duplicate_keys(root, where);
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    for (const auto& o : overrides) apply_override(root, o);
    StrictMap top(root, "", where);
    StudyConfig c;
    c.name = top.text("study", c.name);
    const std::string scene = top.text("scene", "");
    if (scene.empty()) top.fail_at(root, "scene", "is required (the base scene's YAML file)");
    c.scene_path = fs::path(scene).is_absolute() ? scene : (fs::path(base_dir) / scene).string();
    c.scene_set = top.strings("set", {});
    read_sweep(top, c);
    read_reference(top, c.reference);
    read_measures(top, c);
    c.threads = int(top.integer("threads", c.threads, {1, 256}));
    top.finish();
    for (double dt : c.dts)
        if (c.reference.dt > dt)
            fail(fmt::format("{}: 'reference.dt' = {} must not exceed the sweep's smallest dt ({})",
                             origin, c.reference.dt, dt));
    return c;
}

StudyConfig load_study_file(const std::string& path, const std::vector<std::string>& overrides) {
    const std::string text = read_text_file(path, "study file");
    return load_study_text(text, path, fs::path(path).parent_path().string(), overrides);
}

}  // namespace bedload::app
