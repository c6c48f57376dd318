#include "core/scene.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace bedload {

std::vector<std::string> Effects::names() const {
    std::vector<std::string> out;
    if (drag) out.push_back("drag");
    if (added_mass) out.push_back("added_mass");
    if (gravity) out.push_back("gravity");
    if (bed_rebound) out.push_back("bed_rebound");
    if (stopping) out.push_back("stopping");
    if (particle_collisions) out.push_back("particle_collisions");
    if (periodic_x) out.push_back("periodic_x");
    if (lift) out.push_back("lift");
    if (turbulence) out.push_back("turbulence");
    return out;
}

std::string to_string(Mode m) {
    return m == Mode::single ? "single" : "group";
}
std::string to_string(BedModel m) {
    switch (m) {
        case BedModel::geometric:
            return "geometric";
        case BedModel::uniform:
            return "uniform";
        case BedModel::sequence:
            return "sequence";
    }
    return "?";
}
std::string to_string(IntegratorKind k) {
    switch (k) {
        case IntegratorKind::euler:
            return "euler";
        case IntegratorKind::heun:
            return "heun";
        case IntegratorKind::rk4:
            return "rk4";
        case IntegratorKind::rk45:
            return "rk45";
        case IntegratorKind::exponential:
            return "exponential";
    }
    return "?";
}
std::string to_string(CollisionTiming c) {
    switch (c) {
        case CollisionTiming::paper:
            return "paper";
        case CollisionTiming::ordered:
            return "ordered";
        case CollisionTiming::dense:
            return "dense";
    }
    return "?";
}
std::string to_string(ColorBy c) {
    return c == ColorBy::speed ? "speed" : "id";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] =
                std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1u : 0u)});
            diag = up;
        }
    }
    return row[b.size()];
}

namespace {

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    std::size_t best_distance = std::numeric_limits<std::size_t>::max();
    for (const auto& c : candidates) {
        const std::size_t dist = edit_distance(word, c);
        if (dist < best_distance) best_distance = dist, best = c;
    }
    return best;
}

// An allowed interval, printed in error messages.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false, hi_open = false;

    bool contains(double x) const {
        if (!std::isfinite(x)) return false;
        if (lo_open ? !(x > lo) : !(x >= lo)) return false;
        if (hi_open ? !(x < hi) : !(x <= hi)) return false;
        return true;
    }
    std::string describe() const {
        const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
        if (has_lo && has_hi)
            return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
        if (has_lo) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
        if (has_hi) return fmt::format("{} {}", hi_open ? "<" : "<=", hi);
        return "any finite number";
    }
};
const Range any{};
Range positive() {
    return {0.0, Range{}.hi, true, false};
}
Range non_negative() {
    return {0.0, Range{}.hi, false, false};
}
Range closed(double lo, double hi) {
    return {lo, hi, false, false};
}
Range above(double lo) {
    return {lo, Range{}.hi, true, false};
}

struct Context {
    std::string origin;
    std::set<std::string> overridden;

    std::string where(const YAML::Node& node, const std::string& key_path) const {
        for (const auto& o : overridden)
            if (key_path == o || key_path.rfind(o + ".", 0) == 0) return "--set " + o;
        if (node.IsDefined() && node.Mark().line >= 0)
            return fmt::format("{}:{}", origin, node.Mark().line + 1);
        // A section that only a --set created (it has no place in the file).
        for (const auto& o : overridden)
            if (o.rfind(key_path + ".", 0) == 0) return "--set " + o;
        return origin;
    }
};

// Errors are one line: line breaks inside quoted values are shown escaped.
[[noreturn]] void fail(const std::string& msg) {
    std::string line;
    for (const char c : msg) {
        if (c == '\n')
            line += "\\n";
        else if (c == '\r')
            line += "\\r";
        else
            line += c;
    }
    throw InputError(line);
}

// One YAML mapping at a dotted key path. Records which keys were read, so that
// finish() can reject the rest naming the closest valid key.
class Section {
  public:
    Section(YAML::Node node, std::string path, const Context& ctx)
        : node_(std::move(node)), path_(std::move(path)), ctx_(ctx) {
        if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
            fail(
                fmt::format("{}: '{}' must be a mapping of keys", ctx_.where(node_, path_), path_));
    }

    std::string key_path(const std::string& key) const {
        return path_.empty() ? key : path_ + "." + key;
    }
    std::string where(const std::string& key) const {
        const YAML::Node n = get(key);
        return ctx_.where(n.IsDefined() ? n : node_, key_path(key));
    }

    YAML::Node get(const std::string& key) const {
        if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
        for (const auto& kv : node_)
            if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
        return YAML::Node(YAML::NodeType::Undefined);
    }
    bool present(const std::string& key) {
        known_.push_back(key);
        const YAML::Node n = get(key);
        return n.IsDefined() && !n.IsNull();
    }

    Section child(const std::string& key) {
        known_.push_back(key);
        return Section(get(key), key_path(key), ctx_);
    }

    double number(const std::string& key, double fallback, const Range& range) {
        if (!present(key)) return fallback;
        return checked_number(key, get(key), range);
    }
    std::optional<double> optional_number(const std::string& key, const Range& range) {
        if (!present(key)) return std::nullopt;
        return checked_number(key, get(key), range);
    }
    // A number, or the word `auto` (returned as nullopt).
    std::optional<double> number_or_auto(const std::string& key, std::optional<double> fallback,
                                         const Range& range) {
        if (!present(key)) return fallback;
        const YAML::Node n = get(key);
        if (n.IsScalar() && n.Scalar() == "auto") return std::nullopt;
        return checked_number(key, n, range);
    }
    long long integer(const std::string& key, long long fallback, long long lo, long long hi) {
        if (!present(key)) return fallback;
        return checked_integer(key, get(key), lo, hi);
    }
    std::optional<long long> integer_or_auto(const std::string& key, long long lo, long long hi) {
        if (!present(key)) return std::nullopt;
        const YAML::Node n = get(key);
        if (n.IsScalar() && n.Scalar() == "auto") return std::nullopt;
        return checked_integer(key, n, lo, hi);
    }
    bool flag(const std::string& key, bool fallback) {
        if (!present(key)) return fallback;
        try {
            return get(key).as<bool>();
        } catch (const YAML::Exception&) {
            fail(fmt::format("{}: '{}' must be true or false, got '{}'", where(key), key_path(key),
                             scalar_text(get(key))));
        }
    }
    std::string text(const std::string& key, const std::string& fallback) {
        if (!present(key)) return fallback;
        const YAML::Node n = get(key);
        if (!n.IsScalar())
            fail(fmt::format("{}: '{}' must be a string", where(key), key_path(key)));
        return n.Scalar();
    }
    template <class Enum>
    Enum choice(const std::string& key, Enum fallback,
                const std::vector<std::pair<std::string, Enum>>& options) {
        if (!present(key)) return fallback;
        const YAML::Node n = get(key);
        const std::string value = n.IsScalar() ? n.Scalar() : std::string("<not a word>");
        std::vector<std::string> names;
        for (const auto& [name, e] : options) {
            if (name == value) return e;
            names.push_back(name);
        }
        std::string allowed;
        for (const auto& name : names) allowed += (allowed.empty() ? "" : ", ") + name;
        fail(fmt::format("{}: unknown {} '{}' for '{}'; allowed: {} (did you mean '{}'?)",
                         where(key), key, value, key_path(key), allowed, closest(value, names)));
    }
    std::vector<double> number_list(const std::string& key, const Range& range) {
        std::vector<double> out;
        if (!present(key)) return out;
        const YAML::Node n = get(key);
        if (!n.IsSequence())
            fail(fmt::format("{}: '{}' must be a list of numbers", where(key), key_path(key)));
        for (const auto& item : n) out.push_back(checked_number(key, item, range));
        return out;
    }
    std::vector<long long> integer_list(const std::string& key, long long lo, long long hi) {
        std::vector<long long> out;
        if (!present(key)) return out;
        const YAML::Node n = get(key);
        if (n.IsScalar() && n.Scalar() == "all") return out;
        if (!n.IsSequence())
            fail(fmt::format("{}: '{}' must be `all` or a list of integers", where(key),
                             key_path(key)));
        for (const auto& item : n) out.push_back(checked_integer(key, item, lo, hi));
        return out;
    }

    void finish() const {
        if (!node_.IsDefined() || !node_.IsMap()) return;
        for (const auto& kv : node_) {
            const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<complex key>";
            if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
            std::vector<std::string> valid;
            for (const auto& k : known_) valid.push_back(key_path(k));
            fail(fmt::format("{}: unknown key '{}'; did you mean '{}'?",
                             ctx_.where(kv.first, key_path(key)), key_path(key),
                             closest(key_path(key), valid)));
        }
    }

    const YAML::Node& node() const { return node_; }
    const std::string& path() const { return path_; }
    const Context& context() const { return ctx_; }

  private:
    static std::string scalar_text(const YAML::Node& n) {
        return n.IsScalar() ? n.Scalar() : (n.IsSequence() ? "<list>" : "<mapping>");
    }
    double checked_number(const std::string& key, const YAML::Node& n, const Range& range) const {
        double x = 0;
        try {
            if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
            x = n.as<double>();
        } catch (const YAML::Exception&) {
            fail(fmt::format("{}: '{}' must be a number, got '{}'", ctx_.where(n, key_path(key)),
                             key_path(key), scalar_text(n)));
        }
        if (!range.contains(x))
            fail(fmt::format("{}: '{}' = {} is out of range; allowed: {}",
                             ctx_.where(n, key_path(key)), key_path(key), x, range.describe()));
        return x;
    }
    long long checked_integer(const std::string& key, const YAML::Node& n, long long lo,
                              long long hi) const {
        long long x = 0;
        try {
            if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
            x = n.as<long long>();
        } catch (const YAML::Exception&) {
            fail(fmt::format("{}: '{}' must be an integer, got '{}'", ctx_.where(n, key_path(key)),
                             key_path(key), scalar_text(n)));
        }
        if (x < lo || x > hi)
            fail(fmt::format("{}: '{}' = {} is out of range; allowed: [{}, {}]",
                             ctx_.where(n, key_path(key)), key_path(key), x, lo, hi));
        return x;
    }

    YAML::Node node_;
    std::string path_;
    const Context& ctx_;
    std::vector<std::string> known_;
};

// yaml-cpp 0.7 keeps duplicate keys silently; we reject them.
void reject_duplicate_keys(const YAML::Node& node, const std::string& path, const Context& ctx) {
    if (node.IsMap()) {
        std::vector<std::pair<std::string, int>> seen;
        for (const auto& kv : node) {
            const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
            const std::string kp = path.empty() ? key : path + "." + key;
            for (const auto& [k, line] : seen)
                if (k == key && !key.empty())
                    fail(fmt::format("{}: duplicate key '{}' (first given at line {})",
                                     ctx.where(kv.first, kp), kp, line));
            seen.emplace_back(key, kv.first.Mark().line + 1);
            reject_duplicate_keys(kv.second, kp, ctx);
        }
    } else if (node.IsSequence()) {
        for (std::size_t i = 0; i < node.size(); ++i)
            reject_duplicate_keys(node[i], fmt::format("{}[{}]", path, i), ctx);
    }
}

const std::vector<std::string> kEffectNames = {"drag",        "added_mass", "gravity",
                                               "bed_rebound", "stopping",   "particle_collisions",
                                               "periodic_x",  "lift",       "turbulence"};

Effects read_effects(Section& top) {
    if (!top.present("effects")) return Effects{};
    const YAML::Node n = top.get("effects");
    if (!n.IsSequence())
        fail(fmt::format("{}: 'effects' must be a list of effect names", top.where("effects")));
    Effects e;
    e.drag = e.added_mass = e.gravity = e.bed_rebound = e.stopping = false;
    std::set<std::string> seen;
    for (const auto& item : n) {
        const std::string name = item.IsScalar() ? item.Scalar() : "<not a name>";
        const std::string where = top.context().where(item, "effects");
        if (std::find(kEffectNames.begin(), kEffectNames.end(), name) == kEffectNames.end())
            fail(fmt::format("{}: unknown effect '{}'; did you mean '{}'?", where, name,
                             closest(name, kEffectNames)));
        if (!seen.insert(name).second)
            fail(fmt::format("{}: effect '{}' is listed twice", where, name));
        if (name == "drag") e.drag = true;
        if (name == "added_mass") e.added_mass = true;
        if (name == "gravity") e.gravity = true;
        if (name == "bed_rebound") e.bed_rebound = true;
        if (name == "stopping") e.stopping = true;
        if (name == "particle_collisions") e.particle_collisions = true;
        if (name == "periodic_x") e.periodic_x = true;
        if (name == "lift") e.lift = true;
        if (name == "turbulence") e.turbulence = true;
    }
    return e;
}

// Combinations that make no sense are rejected at load time (LAMMPS-style).
void check_combinations(const Scene& s, const std::string& origin) {
    const auto& e = s.effects;
    auto reject = [&](const std::string& why) { fail(fmt::format("{}: {}", origin, why)); };
    if (e.stopping && !e.bed_rebound)
        reject("effect 'stopping' needs 'bed_rebound' (the stop test follows a bed contact)");
    if (e.lift && !e.drag)
        reject("effect 'lift' needs 'drag' (both act through the relative flow)");
    if (e.turbulence && !e.drag)
        reject("effect 'turbulence' needs 'drag' (the fluctuations act through the drag)");
    if (s.bed.model == BedModel::sequence && s.bed.alpha_sequence_deg.empty())
        reject("bed.model: sequence needs a non-empty 'bed.alpha_sequence_deg'");
    if (s.mode == Mode::single) {
        if (e.particle_collisions)
            reject(
                "effect 'particle_collisions' needs mode: group (a single particle has no "
                "partner)");
        if (e.periodic_x)
            reject("effect 'periodic_x' needs mode: group (single runs have no domain)");
        if (s.particles.initial.size() > 1)
            reject(
                fmt::format("mode: single takes at most one entry in 'particles.initial', got {}",
                            s.particles.initial.size()));
    } else {
        if (!s.particles.initial.empty()) {
            if (!s.domain.length)
                reject(
                    "'particles.initial' needs an explicit 'domain.length' (no pre-run is made)");
            if (s.particles.count && *s.particles.count != int(s.particles.initial.size()))
                reject(fmt::format("'particles.count' = {} but 'particles.initial' has {} entries",
                                   *s.particles.count, s.particles.initial.size()));
        } else if (!s.effects.bed_rebound || !s.effects.gravity) {
            reject(
                "mode: group without 'particles.initial' samples its start from a saltation "
                "pre-run, which needs the effects 'gravity' and 'bed_rebound'");
        }
        if (s.domain.length && *s.domain.length < 4 * s.sediment.diameter)
            reject(fmt::format("'domain.length' = {} m is shorter than 4 d = {} m",
                               *s.domain.length, 4 * s.sediment.diameter));
        if (!s.particles.count && s.particles.initial.empty()) {
            const double g = 9.81;
            const double tau = s.flow.tau_star.value_or(
                s.flow.u_star * s.flow.u_star /
                ((s.sediment.specific_gravity - 1) * g * s.sediment.diameter));
            if (tau <= 0.047)
                reject(
                    fmt::format("particles.count: auto needs tau* > 0.047 (Meyer-Peter & "
                                "Mueller predicts no transport); tau* = {:.4g}",
                                tau));
        }
    }
    if (s.run.spin_up >= s.run.t_end)
        reject(fmt::format("'run.spin_up' = {} s must be shorter than 'run.t_end' = {} s",
                           s.run.spin_up, s.run.t_end));
    if (s.stats.bin_width_d > s.stats.max_height_d)
        reject("'stats.bin_width_d' must not exceed 'stats.max_height_d'");
    const int n = s.particles.count.value_or(int(s.particles.initial.size()));
    for (int id : s.output.particles)
        if (n > 0 && id >= n)
            reject(
                fmt::format("'output.particles' names particle {}, but there are only {}", id, n));
}

Scene parse(const YAML::Node& root, const Context& ctx) {
    if (!root.IsMap())
        fail(fmt::format("{}: a scene must be a YAML mapping of sections", ctx.origin));
    Scene s;
    Section top(root, "", ctx);
    s.name = top.text("scene", s.name);
    s.mode = top.choice<Mode>("mode", s.mode, {{"single", Mode::single}, {"group", Mode::group}});

    {
        Section f = top.child("fluid");
        s.fluid.density = f.number("density", s.fluid.density, positive());
        s.fluid.viscosity = f.number("viscosity", s.fluid.viscosity, positive());
        f.finish();
    }
    {
        Section f = top.child("sediment");
        s.sediment.diameter = f.number("diameter", s.sediment.diameter, positive());
        s.sediment.specific_gravity =
            f.number("specific_gravity", s.sediment.specific_gravity, above(1.0));
        s.sediment.drag_coefficient_inf =
            f.number("drag_coefficient_inf", s.sediment.drag_coefficient_inf, non_negative());
        s.sediment.added_mass_coefficient =
            f.number("added_mass_coefficient", s.sediment.added_mass_coefficient, closed(0, 10));
        f.finish();
    }
    {
        Section f = top.child("flow");
        s.flow.u_star = f.number("u_star", s.flow.u_star, non_negative());
        s.flow.tau_star = f.optional_number("tau_star", positive());
        s.flow.depth = f.optional_number("depth", positive());
        s.flow.slope = f.optional_number("slope", positive());
        s.flow.mean_velocity = f.optional_number("mean_velocity", non_negative());
        s.flow.log_origin_d = f.number("log_origin_d", s.flow.log_origin_d, closed(-1.0, 0.0));
        s.flow.roughness_d = f.number("roughness_d", s.flow.roughness_d, positive());
        s.flow.kappa = f.number("kappa", s.flow.kappa, {0.0, 1.0, true, false});
        f.finish();
    }
    {
        Section f = top.child("bed");
        s.bed.model = f.choice<BedModel>("model", s.bed.model,
                                         {{"geometric", BedModel::geometric},
                                          {"uniform", BedModel::uniform},
                                          {"sequence", BedModel::sequence}});
        s.bed.spacing_d = f.number("spacing_d", s.bed.spacing_d, {0.0, 2.0, true, false});
        s.bed.jitter_d = f.number("jitter_d", s.bed.jitter_d, closed(0.0, 0.5));
        s.bed.e = f.number("e", s.bed.e, closed(0, 1));
        s.bed.f = f.number("f", s.bed.f, closed(0, 1));
        s.bed.stop_protrusion_d =
            f.number("stop_protrusion_d", s.bed.stop_protrusion_d, closed(0, 1));
        s.bed.alpha_max_deg =
            f.number("alpha_max_deg", s.bed.alpha_max_deg, {0.0, 90.0, false, true});
        s.bed.alpha_sequence_deg = f.number_list("alpha_sequence_deg", {-90.0, 90.0, true, true});
        f.finish();
    }
    {
        Section f = top.child("particles");
        if (auto c = f.integer_or_auto("count", 1, 100'000'000)) s.particles.count = int(*c);
        s.particles.e_p = f.number("e_p", s.particles.e_p, closed(0, 1));
        s.particles.f_p = f.number("f_p", s.particles.f_p, closed(0, 1));
        s.particles.elastic_below =
            f.number("elastic_below", s.particles.elastic_below, non_negative());
        s.particles.pickup_u_ustar = f.number("pickup_u_ustar", s.particles.pickup_u_ustar, any);
        s.particles.pickup_v_ustar = f.number("pickup_v_ustar", s.particles.pickup_v_ustar, any);
        s.particles.pickup_y_d = f.number("pickup_y_d", s.particles.pickup_y_d, closed(0.5, 50.0));
        if (f.present("initial")) {
            const YAML::Node list = f.get("initial");
            if (!list.IsSequence())
                fail(fmt::format("{}: 'particles.initial' must be a list of {{x, y, u, v}}",
                                 f.where("initial")));
            for (std::size_t i = 0; i < list.size(); ++i) {
                Section p(list[i], fmt::format("particles.initial[{}]", i), ctx);
                InitialState st{};
                for (const char* k : {"x", "y", "u", "v"})
                    if (!p.present(k))
                        fail(fmt::format("{}: '{}' needs '{}'", ctx.where(list[i], p.path()),
                                         p.path(), k));
                st.x = p.number("x", 0, any);
                st.y = p.number("y", 0, any);
                st.u = p.number("u", 0, any);
                st.v = p.number("v", 0, any);
                p.finish();
                s.particles.initial.push_back(st);
            }
        }
        f.finish();
    }
    {
        Section f = top.child("domain");
        s.domain.length = f.number_or_auto("length", std::nullopt, positive());
        s.domain.initial_length = f.number("initial_length", s.domain.initial_length, positive());
        f.finish();
    }
    s.effects = read_effects(top);
    {
        Section f = top.child("numerics");
        s.numerics.integrator =
            f.choice<IntegratorKind>("integrator", s.numerics.integrator,
                                     {{"euler", IntegratorKind::euler},
                                      {"heun", IntegratorKind::heun},
                                      {"rk4", IntegratorKind::rk4},
                                      {"rk45", IntegratorKind::rk45},
                                      {"exponential", IntegratorKind::exponential}});
        s.numerics.dt = f.number("dt", s.numerics.dt, {0.0, 1.0, true, false});
        s.numerics.collision_timing =
            f.choice<CollisionTiming>("collision_timing", s.numerics.collision_timing,
                                      {{"paper", CollisionTiming::paper},
                                       {"ordered", CollisionTiming::ordered},
                                       {"dense", CollisionTiming::dense}});
        s.numerics.max_contacts_per_particle = int(f.integer(
            "max_contacts_per_particle", s.numerics.max_contacts_per_particle, 1, 1'000'000));
        s.numerics.rtol = f.number("rtol", s.numerics.rtol, {0.0, 1.0, true, false});
        s.numerics.atol = f.number("atol", s.numerics.atol, positive());
        f.finish();
    }
    {
        Section f = top.child("run");
        s.run.t_end = f.number("t_end", s.run.t_end, positive());
        s.run.spin_up = f.number("spin_up", s.run.spin_up, non_negative());
        s.run.block = f.number("block", s.run.block, positive());
        s.run.convergence_tol = f.number("convergence_tol", s.run.convergence_tol, positive());
        s.run.min_blocks = int(f.integer("min_blocks", s.run.min_blocks, 1, 1'000'000));
        s.run.seed = std::uint64_t(
            f.integer("seed", (long long)s.run.seed, 0, std::numeric_limits<long long>::max()));
        s.run.output_stride =
            int(f.integer("output_stride", s.run.output_stride, 1, 1'000'000'000));
        s.run.prerun_t_end = f.number("prerun_t_end", s.run.prerun_t_end, positive());
        f.finish();
    }
    {
        Section f = top.child("stats");
        s.stats.bin_width_d = f.number("bin_width_d", s.stats.bin_width_d, positive());
        s.stats.max_height_d = f.number("max_height_d", s.stats.max_height_d, closed(1, 1000));
        f.finish();
    }
    {
        Section f = top.child("output");
        s.output.trajectories = f.flag("trajectories", s.output.trajectories);
        s.output.t_start = f.optional_number("t_start", non_negative());
        s.output.t_stop = f.optional_number("t_stop", non_negative());
        for (auto id : f.integer_list("particles", 0, 100'000'000))
            s.output.particles.push_back(int(id));
        s.output.float32 = f.flag("float32", s.output.float32);
        s.output.events = f.flag("events", s.output.events);
        s.output.events_t_start = f.optional_number("events_t_start", non_negative());
        s.output.events_t_stop = f.optional_number("events_t_stop", non_negative());
        for (auto id : f.integer_list("events_particles", 0, 100'000'000))
            s.output.events_particles.push_back(int(id));
        f.finish();
    }
    {
        Section f = top.child("lift");
        s.lift.coefficient = f.number("coefficient", s.lift.coefficient, closed(0, 10));
        f.finish();
    }
    {
        Section f = top.child("turbulence");
        s.turbulence.intensity_u = f.number("intensity_u", s.turbulence.intensity_u, closed(0, 10));
        s.turbulence.intensity_v = f.number("intensity_v", s.turbulence.intensity_v, closed(0, 10));
        s.turbulence.timescale = f.number("timescale", s.turbulence.timescale, positive());
        f.finish();
    }
    {
        Section f = top.child("render");
        s.render.frames = int(f.integer("frames", s.render.frames, 1, 52));
        s.render.interval = f.number("interval", s.render.interval, positive());
        s.render.start = f.number_or_auto("start", std::nullopt, non_negative());
        s.render.width = int(f.integer("width", s.render.width, 16, 16384));
        if (auto h = f.integer_or_auto("height", 16, 16384)) s.render.height = int(*h);
        s.render.color_by = f.choice<ColorBy>("color_by", s.render.color_by,
                                              {{"speed", ColorBy::speed}, {"id", ColorBy::id}});
        s.render.arrows = f.flag("arrows", s.render.arrows);
        s.render.trails = int(f.integer("trails", s.render.trails, 0, 1000));
        s.render.fps = f.number("fps", s.render.fps, {0.0, 240.0, true, false});
        s.render.movie_start = f.number_or_auto("movie_start", std::nullopt, non_negative());
        s.render.movie_stop = f.number_or_auto("movie_stop", std::nullopt, non_negative());
        s.render.movie_width = int(f.integer("movie_width", s.render.movie_width, 16, 16384));
        s.render.movie_height = int(f.integer("movie_height", s.render.movie_height, 16, 16384));
        s.render.movie_speed = f.number("movie_speed", s.render.movie_speed, positive());
        s.render.speed_max_ustar = f.number_or_auto("speed_max_ustar", std::nullopt, positive());
        f.finish();
    }
    top.finish();
    check_combinations(s, ctx.origin);
    return s;
}

void apply_override(YAML::Node& root, const std::string& assignment, Context& ctx) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        fail(fmt::format("--set '{}': expected key.path=value", assignment));
    const std::string path = assignment.substr(0, eq);
    const std::string value_text = assignment.substr(eq + 1);
    YAML::Node value;
    try {
        value = YAML::Load(value_text);
    } catch (const YAML::ParserException& e) {
        fail(fmt::format("--set {}: YAML syntax error in the value: {}", path, e.msg));
    }
    std::vector<std::string> parts;
    std::stringstream ss(path);
    for (std::string part; std::getline(ss, part, '.');) {
        if (part.empty()) fail(fmt::format("--set '{}': empty key in the path", assignment));
        parts.push_back(part);
    }
    YAML::Node node = root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
        YAML::Node next = node[parts[i]];
        if (!next.IsDefined() || next.IsNull()) {
            node[parts[i]] = YAML::Node(YAML::NodeType::Map);
            next.reset(node[parts[i]]);
        }
        if (!next.IsMap()) fail(fmt::format("--set {}: '{}' is not a section", path, parts[i]));
        node.reset(next);
    }
    node[parts.back()] = value;
    ctx.overridden.insert(path);
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(fmt::format("{}: cannot open the scene file", path));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& origin,
                      const std::vector<std::string>& overrides) {
    Context ctx{origin, {}};
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        fail(fmt::format("{}:{}: YAML syntax error: {}", origin, e.mark.line + 1, e.msg));
    }
    reject_duplicate_keys(root, "", ctx);
    if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    for (const auto& o : overrides) apply_override(root, o, ctx);
    return parse(root, ctx);
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
    return load_scene_text(read_file(path), path, overrides);
}

namespace {
std::string num(double x) {
    return fmt::format("{}", x);
}
template <class T>
void emit_optional(YAML::Emitter& out, const char* key, const std::optional<T>& v,
                   const char* absent = nullptr) {
    out << YAML::Key << key << YAML::Value;
    if (v) {
        if constexpr (std::is_floating_point_v<T>)
            out << num(*v);
        else
            out << *v;
    } else if (absent) {
        out << absent;
    } else {
        out << YAML::Null;
    }
}
void emit_ints(YAML::Emitter& out, const char* key, const std::vector<int>& ids) {
    out << YAML::Key << key << YAML::Value;
    if (ids.empty()) {
        out << "all";
        return;
    }
    out << YAML::Flow << YAML::BeginSeq;
    for (int id : ids) out << id;
    out << YAML::EndSeq;
}
}  // namespace

std::string emit_scene(const Scene& s) {
    YAML::Emitter out;
    out << YAML::BeginMap;
    out << YAML::Key << "scene" << YAML::Value << s.name;
    out << YAML::Key << "mode" << YAML::Value << to_string(s.mode);

    out << YAML::Key << "fluid" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "density" << YAML::Value << num(s.fluid.density);
    out << YAML::Key << "viscosity" << YAML::Value << num(s.fluid.viscosity);
    out << YAML::EndMap;

    out << YAML::Key << "sediment" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "diameter" << YAML::Value << num(s.sediment.diameter);
    out << YAML::Key << "specific_gravity" << YAML::Value << num(s.sediment.specific_gravity);
    out << YAML::Key << "drag_coefficient_inf" << YAML::Value
        << num(s.sediment.drag_coefficient_inf);
    out << YAML::Key << "added_mass_coefficient" << YAML::Value
        << num(s.sediment.added_mass_coefficient);
    out << YAML::EndMap;

    out << YAML::Key << "flow" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "u_star" << YAML::Value << num(s.flow.u_star);
    emit_optional(out, "tau_star", s.flow.tau_star);
    emit_optional(out, "depth", s.flow.depth);
    emit_optional(out, "slope", s.flow.slope);
    emit_optional(out, "mean_velocity", s.flow.mean_velocity);
    out << YAML::Key << "log_origin_d" << YAML::Value << num(s.flow.log_origin_d);
    out << YAML::Key << "roughness_d" << YAML::Value << num(s.flow.roughness_d);
    out << YAML::Key << "kappa" << YAML::Value << num(s.flow.kappa);
    out << YAML::EndMap;

    out << YAML::Key << "bed" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << to_string(s.bed.model);
    out << YAML::Key << "spacing_d" << YAML::Value << num(s.bed.spacing_d);
    out << YAML::Key << "jitter_d" << YAML::Value << num(s.bed.jitter_d);
    out << YAML::Key << "e" << YAML::Value << num(s.bed.e);
    out << YAML::Key << "f" << YAML::Value << num(s.bed.f);
    out << YAML::Key << "stop_protrusion_d" << YAML::Value << num(s.bed.stop_protrusion_d);
    out << YAML::Key << "alpha_max_deg" << YAML::Value << num(s.bed.alpha_max_deg);
    out << YAML::Key << "alpha_sequence_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double a : s.bed.alpha_sequence_deg) out << num(a);
    out << YAML::EndSeq;
    out << YAML::EndMap;

    out << YAML::Key << "particles" << YAML::Value << YAML::BeginMap;
    emit_optional(out, "count", s.particles.count, "auto");
    out << YAML::Key << "e_p" << YAML::Value << num(s.particles.e_p);
    out << YAML::Key << "f_p" << YAML::Value << num(s.particles.f_p);
    out << YAML::Key << "elastic_below" << YAML::Value << num(s.particles.elastic_below);
    out << YAML::Key << "pickup_u_ustar" << YAML::Value << num(s.particles.pickup_u_ustar);
    out << YAML::Key << "pickup_v_ustar" << YAML::Value << num(s.particles.pickup_v_ustar);
    out << YAML::Key << "pickup_y_d" << YAML::Value << num(s.particles.pickup_y_d);
    if (!s.particles.initial.empty()) {
        out << YAML::Key << "initial" << YAML::Value << YAML::BeginSeq;
        for (const auto& st : s.particles.initial) {
            out << YAML::Flow << YAML::BeginMap;
            out << YAML::Key << "x" << YAML::Value << num(st.x);
            out << YAML::Key << "y" << YAML::Value << num(st.y);
            out << YAML::Key << "u" << YAML::Value << num(st.u);
            out << YAML::Key << "v" << YAML::Value << num(st.v);
            out << YAML::EndMap;
        }
        out << YAML::EndSeq;
    }
    out << YAML::EndMap;

    out << YAML::Key << "domain" << YAML::Value << YAML::BeginMap;
    emit_optional(out, "length", s.domain.length, "auto");
    out << YAML::Key << "initial_length" << YAML::Value << num(s.domain.initial_length);
    out << YAML::EndMap;

    out << YAML::Key << "effects" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& name : s.effects.names()) out << name;
    out << YAML::EndSeq;

    out << YAML::Key << "numerics" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "integrator" << YAML::Value << to_string(s.numerics.integrator);
    out << YAML::Key << "dt" << YAML::Value << num(s.numerics.dt);
    out << YAML::Key << "collision_timing" << YAML::Value << to_string(s.numerics.collision_timing);
    out << YAML::Key << "max_contacts_per_particle" << YAML::Value
        << s.numerics.max_contacts_per_particle;
    out << YAML::Key << "rtol" << YAML::Value << num(s.numerics.rtol);
    out << YAML::Key << "atol" << YAML::Value << num(s.numerics.atol);
    out << YAML::EndMap;

    out << YAML::Key << "run" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "t_end" << YAML::Value << num(s.run.t_end);
    out << YAML::Key << "spin_up" << YAML::Value << num(s.run.spin_up);
    out << YAML::Key << "block" << YAML::Value << num(s.run.block);
    out << YAML::Key << "convergence_tol" << YAML::Value << num(s.run.convergence_tol);
    out << YAML::Key << "min_blocks" << YAML::Value << s.run.min_blocks;
    out << YAML::Key << "seed" << YAML::Value << s.run.seed;
    out << YAML::Key << "output_stride" << YAML::Value << s.run.output_stride;
    out << YAML::Key << "prerun_t_end" << YAML::Value << num(s.run.prerun_t_end);
    out << YAML::EndMap;

    out << YAML::Key << "stats" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "bin_width_d" << YAML::Value << num(s.stats.bin_width_d);
    out << YAML::Key << "max_height_d" << YAML::Value << num(s.stats.max_height_d);
    out << YAML::EndMap;

    out << YAML::Key << "output" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "trajectories" << YAML::Value << s.output.trajectories;
    emit_optional(out, "t_start", s.output.t_start);
    emit_optional(out, "t_stop", s.output.t_stop);
    emit_ints(out, "particles", s.output.particles);
    out << YAML::Key << "float32" << YAML::Value << s.output.float32;
    out << YAML::Key << "events" << YAML::Value << s.output.events;
    emit_optional(out, "events_t_start", s.output.events_t_start);
    emit_optional(out, "events_t_stop", s.output.events_t_stop);
    emit_ints(out, "events_particles", s.output.events_particles);
    out << YAML::EndMap;

    out << YAML::Key << "lift" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "coefficient" << YAML::Value << num(s.lift.coefficient);
    out << YAML::EndMap;

    out << YAML::Key << "turbulence" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "intensity_u" << YAML::Value << num(s.turbulence.intensity_u);
    out << YAML::Key << "intensity_v" << YAML::Value << num(s.turbulence.intensity_v);
    out << YAML::Key << "timescale" << YAML::Value << num(s.turbulence.timescale);
    out << YAML::EndMap;

    out << YAML::Key << "render" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "frames" << YAML::Value << s.render.frames;
    out << YAML::Key << "interval" << YAML::Value << num(s.render.interval);
    emit_optional(out, "start", s.render.start, "auto");
    out << YAML::Key << "width" << YAML::Value << s.render.width;
    emit_optional(out, "height", s.render.height, "auto");
    out << YAML::Key << "color_by" << YAML::Value << to_string(s.render.color_by);
    out << YAML::Key << "arrows" << YAML::Value << s.render.arrows;
    out << YAML::Key << "trails" << YAML::Value << s.render.trails;
    out << YAML::Key << "fps" << YAML::Value << num(s.render.fps);
    emit_optional(out, "movie_start", s.render.movie_start, "auto");
    emit_optional(out, "movie_stop", s.render.movie_stop, "auto");
    out << YAML::Key << "movie_width" << YAML::Value << s.render.movie_width;
    out << YAML::Key << "movie_height" << YAML::Value << s.render.movie_height;
    out << YAML::Key << "movie_speed" << YAML::Value << num(s.render.movie_speed);
    emit_optional(out, "speed_max_ustar", s.render.speed_max_ustar, "auto");
    out << YAML::EndMap;

    out << YAML::EndMap;
    return std::string(out.c_str()) + "\n";
}

}  // namespace bedload
