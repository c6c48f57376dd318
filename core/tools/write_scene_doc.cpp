// write_scene_doc DOC.md: rewrites the scene-key tables of DOC.md (docs/scene.md) from
// the table of keys, leaving the prose as it is (see core/scene_doc.hpp).
#include <fmt/format.h>

#include <fstream>

#include "core/error.hpp"
#include "core/scene_doc.hpp"
#include "core/strict_yaml.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        fmt::print(stderr, "usage: {} docs/scene.md\n", argv[0]);
        return 2;
    }
    try {
        const std::string doc = bedload::read_text_file(argv[1], "scene doc");
        const std::string updated = bedload::with_scene_key_tables(doc);
        if (updated == doc) return 0;
        std::ofstream(argv[1], std::ios::binary) << updated;
        fmt::print("{}: the scene-key tables are rewritten\n", argv[1]);
    } catch (const bedload::InputError& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    return 0;
}
