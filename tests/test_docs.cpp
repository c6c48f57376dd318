// docs/scene.md documents every scene key (spec 4: "Every key is documented in the
// repo"), with the defaults the code really has. The test reads the keys two ways:
// from what core/scene.cpp's parser asks for, and from the effective scene that
// emit_scene writes; each must be in the doc, and each documented key must exist.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <regex>
#include <set>
#include <string>

#include "core/scene.hpp"
#include "test_util.hpp"

using namespace bedload;

namespace {

std::string doc() {
    return test::read_text((test::kSource / "docs" / "scene.md").string());
}

// Dotted key paths (and their scalar text) of an emitted scene; list items of
// mappings become `path[]`, lists of scalars one value.
void flatten(const YAML::Node& n, const std::string& path,
             std::map<std::string, std::string>& out) {
    if (n.IsMap()) {
        for (const auto& kv : n)
            flatten(kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar(),
                    out);
    } else if (n.IsSequence()) {
        std::string joined;
        for (const auto& item : n) {
            if (item.IsScalar())
                joined += (joined.empty() ? "" : ",") + item.Scalar();
            else
                flatten(item, path + "[]", out);
        }
        out[path] = "[" + joined + "]";
    } else {
        out[path] = n.IsNull() ? "~" : n.Scalar();
    }
}

std::map<std::string, std::string> emitted_keys(const Scene& s) {
    std::map<std::string, std::string> out;
    flatten(YAML::Load(emit_scene(s)), "", out);
    return out;
}

// The keys core/scene.cpp's parser reads: `top.<reader>("key")` at the top level,
// (any reader: number, choice<...>, number_list, present...),
// `f.<reader>("key")` inside the section of the last `top.child("section")`, and
// `p.<reader>("key")` inside an item of `particles.initial`.
std::set<std::string> parsed_keys() {
    const std::string src = test::read_text((test::kSource / "core" / "scene.cpp").string());
    const std::regex call(R"re(\b(top|f|p)\.(\w+)(<\w+>)?\(\s*"(\w+)")re");
    std::set<std::string> keys;
    std::string section;
    for (auto it = std::sregex_iterator(src.begin(), src.end(), call); it != std::sregex_iterator();
         ++it) {
        const std::string var = (*it)[1], method = (*it)[2], key = (*it)[4];
        if (var == "top" && method == "child") {
            section = key;
            continue;
        }
        if (var == "top") keys.insert(key);
        if (var == "f") keys.insert(section + "." + key);
        if (var == "p") keys.insert("particles.initial[]." + key);
    }
    return keys;
}

// The first column of the doc's key tables: `section.key` or a top-level key.
std::map<std::string, std::string> documented_defaults() {
    std::map<std::string, std::string> out;
    const std::regex row(R"(^\| `([a-z0-9_.]+)` \|[^|]*\|[^|]*\| ([^|]*) \|)");
    for (const auto& line : test::lines_of(doc())) {
        std::smatch m;
        if (std::regex_search(line, m, row)) out[m[1]] = m[2];
    }
    return out;
}

// A documented default as the emitter writes it.
std::string normalized(std::string v) {
    std::string out;
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (v.compare(k, 3, "\u2212") == 0) {  // the doc's minus sign
            out += '-';
            k += 2;
        } else if (v[k] != '`') {
            out += v[k];
        }
    }
    if (out.rfind("absent", 0) == 0) return "~";
    if (!out.empty() && out[0] == '[') {
        std::string list;
        for (char c : out)
            if (c != ' ') list += c;
        return list;
    }
    return out.substr(0, out.find(' '));
}

bool same_value(const std::string& a, const std::string& b) {
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double x = std::strtod(a.c_str(), &end_a), y = std::strtod(b.c_str(), &end_b);
    if (!a.empty() && !b.empty() && *end_a == '\0' && *end_b == '\0') return x == y;
    return a == b;
}

}  // namespace

TEST(SceneDoc, EveryKeyTheParserReadsIsDocumented) {
    const std::string text = doc();
    const auto keys = parsed_keys();
    ASSERT_GE(keys.size(), 70u) << "the scan of core/scene.cpp found too few keys";
    for (const auto& key : keys) {
        if (key.rfind("particles.initial[].", 0) == 0) {
            EXPECT_NE(text.find("`{x, y, u, v}`"), std::string::npos);
            EXPECT_NE(std::string("xyuv").find(key.back()), std::string::npos) << key;
            continue;
        }
        EXPECT_NE(text.find("| `" + key + "` |"), std::string::npos)
            << key << " is parsed in core/scene.cpp but has no row in docs/scene.md";
    }
}

TEST(SceneDoc, EveryKeyTheParserReadsIsInTheEffectiveScene) {
    // A key the parser reads but emit_scene drops would not survive `run RUN.h5`.
    Scene s;
    s.particles.initial = {InitialState{0.01, 0.002, 0.0, 0.0}};
    const auto emitted = emitted_keys(s);
    const auto parsed = parsed_keys();
    for (const auto& key : parsed)
        EXPECT_TRUE(emitted.count(key)) << key << " is parsed but not emitted";
    for (const auto& [key, value] : emitted)
        EXPECT_TRUE(parsed.count(key)) << key << " is emitted but not parsed";
}

TEST(SceneDoc, EveryDocumentedKeyExistsWithItsDocumentedDefault) {
    const auto documented = documented_defaults();
    const auto defaults = emitted_keys(Scene{});
    ASSERT_GE(documented.size(), 70u);
    for (const auto& [key, doc_default] : documented) {
        if (key == "particles.initial") {
            EXPECT_EQ(doc_default, "empty");
            continue;
        }
        ASSERT_TRUE(defaults.count(key)) << key << " is documented but is no scene key";
        EXPECT_TRUE(same_value(normalized(doc_default), defaults.at(key)))
            << key << ": documented default '" << doc_default << "', code default '"
            << defaults.at(key) << "'";
    }
}

TEST(SceneDoc, EffectsTableListsTheContractNames) {
    const std::string text = doc();
    for (const std::string name : {"drag", "added_mass", "gravity", "bed_rebound", "stopping",
                                   "particle_collisions", "periodic_x", "lift", "turbulence"}) {
        EXPECT_NE(text.find("| `" + name + "` |"), std::string::npos) << name;
        // Each is a name the loader knows (turbulence is known and refused).
        try {
            load_scene_text(
                "mode: group\ndomain: {length: 0.1}\nparticles:\n  initial: [{x: 0, "
                "y: 0.002, u: 0, v: 0}]\neffects: [drag, " +
                    (name == "drag" ? std::string("gravity") : name) + "]\n",
                "effects");
        } catch (const InputError& e) {
            EXPECT_EQ(std::string(e.what()).find("unknown effect"), std::string::npos)
                << name << ": " << e.what();
        }
    }
}
