// Strict reading of the study and hard-case files, in the manner of scenes: every key
// is known, unknown keys are rejected naming the closest valid one, values are
// range-checked, and every error is one line that says where.
#pragma once
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/scene.hpp"

namespace bedload::app {

class StrictMap {
  public:
    StrictMap(YAML::Node node, std::string path, std::string origin)
        : node_(std::move(node)), path_(std::move(path)), origin_(std::move(origin)) {
        if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
            throw InputError(fmt::format("{}: '{}' must be a mapping of keys", where(node_),
                                         path_.empty() ? "the file" : path_));
    }

    std::string key_path(const std::string& key) const {
        return path_.empty() ? key : path_ + "." + key;
    }
    std::string where(const YAML::Node& n) const {
        if (n.IsDefined() && n.Mark().line >= 0)
            return fmt::format("{}:{}", origin_, n.Mark().line + 1);
        return origin_;
    }
    const std::string& origin() const { return origin_; }

    // The node at `key` (undefined when absent); marks the key as known.
    YAML::Node raw(const std::string& key) {
        known_.push_back(key);
        if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
        for (const auto& kv : node_)
            if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
        return YAML::Node(YAML::NodeType::Undefined);
    }
    bool present(const std::string& key) {
        const YAML::Node n = raw(key);
        return n.IsDefined() && !n.IsNull();
    }
    StrictMap child(const std::string& key) { return StrictMap(raw(key), key_path(key), origin_); }

    [[noreturn]] void fail_at(const YAML::Node& n, const std::string& key,
                              const std::string& what) const {
        throw InputError(
            fmt::format("{}: '{}' {}", where(n.IsDefined() ? n : node_), key_path(key), what));
    }

    double number(const std::string& key, double fallback, double lo, double hi,
                  bool lo_open = false) {
        if (!present(key)) return fallback;
        return checked(key, raw(key), lo, hi, lo_open);
    }
    double required_number(const std::string& key, double lo, double hi, bool lo_open = false) {
        if (!present(key)) fail_at(node_, key, "is required");
        return checked(key, raw(key), lo, hi, lo_open);
    }
    long long integer(const std::string& key, long long fallback, long long lo, long long hi) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        long long x = 0;
        try {
            if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
            x = n.as<long long>();
        } catch (const YAML::Exception&) {
            fail_at(n, key, "must be an integer");
        }
        if (x < lo || x > hi)
            fail_at(n, key, fmt::format("= {} is out of range [{}, {}]", x, lo, hi));
        return x;
    }
    bool flag(const std::string& key, bool fallback) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        try {
            return n.as<bool>();
        } catch (const YAML::Exception&) {
            fail_at(n, key, "must be true or false");
        }
    }
    std::string text(const std::string& key, const std::string& fallback) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        if (!n.IsScalar()) fail_at(n, key, "must be a string");
        return n.Scalar();
    }
    std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                                double lo, double hi, bool lo_open = false) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        if (!n.IsSequence() || n.size() == 0)
            fail_at(n, key, "must be a non-empty list of numbers");
        std::vector<double> out;
        for (const auto& item : n) out.push_back(checked(key, item, lo, hi, lo_open));
        return out;
    }
    std::vector<std::string> strings(const std::string& key,
                                     const std::vector<std::string>& fallback) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        if (!n.IsSequence()) fail_at(n, key, "must be a list");
        std::vector<std::string> out;
        for (const auto& item : n) {
            if (!item.IsScalar()) fail_at(item, key, "must be a list of strings");
            out.push_back(item.Scalar());
        }
        return out;
    }
    // A list of names, each from `allowed`.
    std::vector<std::string> words(const std::string& key, const std::vector<std::string>& fallback,
                                   const std::vector<std::string>& allowed) {
        if (!present(key)) return fallback;
        const YAML::Node n = raw(key);
        if (!n.IsSequence() || n.size() == 0) fail_at(n, key, "must be a non-empty list of names");
        std::vector<std::string> out;
        for (const auto& item : n) out.push_back(word_of(key, item, allowed));
        return out;
    }
    std::string word(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed) {
        if (!present(key)) return fallback;
        return word_of(key, raw(key), allowed);
    }

    void finish() const {
        if (!node_.IsDefined() || !node_.IsMap()) return;
        for (const auto& kv : node_) {
            const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "<complex key>";
            bool known = false;
            for (const auto& k : known_) known = known || k == key;
            if (known) continue;
            std::vector<std::string> valid;
            for (const auto& k : known_) valid.push_back(key_path(k));
            throw InputError(fmt::format("{}: unknown key '{}'; did you mean '{}'?",
                                         where(kv.first), key_path(key),
                                         closest(key_path(key), valid)));
        }
    }

    static std::string closest(const std::string& word, const std::vector<std::string>& options) {
        std::string best;
        std::size_t best_distance = std::numeric_limits<std::size_t>::max();
        for (const auto& c : options) {
            const std::size_t dist = edit_distance(word, c);
            if (dist < best_distance) best_distance = dist, best = c;
        }
        return best;
    }

  private:
    double checked(const std::string& key, const YAML::Node& n, double lo, double hi,
                   bool lo_open) const {
        double x = 0;
        try {
            if (!n.IsScalar()) throw YAML::Exception(YAML::Mark::null_mark(), "");
            x = n.as<double>();
        } catch (const YAML::Exception&) {
            fail_at(n, key, "must be a number");
        }
        const bool ok = std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi;
        if (!ok)
            fail_at(n, key,
                    fmt::format("= {} is out of range {}{}, {}]", x, lo_open ? "(" : "[", lo, hi));
        return x;
    }
    std::string word_of(const std::string& key, const YAML::Node& n,
                        const std::vector<std::string>& allowed) const {
        const std::string value = n.IsScalar() ? n.Scalar() : "<not a name>";
        for (const auto& a : allowed)
            if (a == value) return value;
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail_at(n, key,
                fmt::format("has unknown value '{}'; allowed: {} (did you mean '{}'?)", value, list,
                            closest(value, allowed)));
    }

    YAML::Node node_;
    std::string path_, origin_;
    std::vector<std::string> known_;
};

// yaml-cpp keeps duplicate keys silently; like scenes, these files reject them.
inline void reject_duplicate_keys(const YAML::Node& node, const std::string& origin) {
    if (node.IsMap()) {
        std::vector<std::string> seen;
        for (const auto& kv : node) {
            const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
            for (const auto& k : seen)
                if (k == key && !key.empty())
                    throw InputError(fmt::format("{}:{}: duplicate key '{}'", origin,
                                                 kv.first.Mark().line + 1, key));
            seen.push_back(key);
            reject_duplicate_keys(kv.second, origin);
        }
    } else if (node.IsSequence()) {
        for (const auto& item : node) reject_duplicate_keys(item, origin);
    }
}

// Applies `key.path=value` overrides (value parsed as YAML) to a loaded document.
inline void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides) {
    for (const auto& assignment : overrides) {
        const auto eq = assignment.find('=');
        if (eq == std::string::npos || eq == 0)
            throw InputError(fmt::format("--set '{}': expected key.path=value", assignment));
        YAML::Node value;
        try {
            value = YAML::Load(assignment.substr(eq + 1));
        } catch (const YAML::ParserException& e) {
            throw InputError(fmt::format("--set {}: YAML syntax error in the value: {}",
                                         assignment.substr(0, eq), e.msg));
        }
        std::vector<std::string> parts;
        std::string path = assignment.substr(0, eq);
        for (std::size_t start = 0;;) {
            const auto dot = path.find('.', start);
            parts.push_back(path.substr(start, dot - start));
            if (parts.back().empty())
                throw InputError(fmt::format("--set '{}': empty key in the path", assignment));
            if (dot == std::string::npos) break;
            start = dot + 1;
        }
        YAML::Node node = root;
        for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
            YAML::Node next = node[parts[i]];
            if (!next.IsDefined() || next.IsNull()) {
                node[parts[i]] = YAML::Node(YAML::NodeType::Map);
                next.reset(node[parts[i]]);
            }
            if (!next.IsMap())
                throw InputError(fmt::format("--set {}: '{}' is not a section", path, parts[i]));
            node.reset(next);
        }
        node[parts.back()] = value;
    }
}

}  // namespace bedload::app
