// docs/scene.md's key tables, printed from the table of keys (core/scene_keys.cpp).
// Each table sits between the marker lines
//   <!-- scene keys: SECTION -->   (SECTION is `top level` or a section's name)
//   <!-- end of scene keys -->
// and the prose around them is the doc's own. `cmake --build build --target scene_doc`
// rewrites the tables; tests/test_docs.cpp fails when the committed doc is stale.
#pragma once
#include <string>
#include <string_view>

namespace bedload {

// The markdown table of one section's keys ("" for the top level).
std::string scene_key_table(std::string_view section);

// `doc` with every marked table replaced by the current one. Throws InputError for a
// marker without its end or one naming no section.
std::string with_scene_key_tables(const std::string& doc);

}  // namespace bedload
