// The run file's layout is the schema's (runfile/schema.hpp): a complete group run holds
// every group, dataset and attribute the schema names, nothing it does not name, and each
// dataset carries the schema's unit.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "runfile/reader.hpp"
#include "test_util.hpp"

using namespace bedload;
using namespace bedload::test;
namespace rs = bedload::run_schema;

namespace {

std::string group_run(const TempDir& dir) {
    return run_config(dir, "table1_group.yaml", "run.h5");
}

std::string attribute_path(const std::string& object, const std::string& name) {
    return object + "@" + name;
}

}  // namespace

TEST(RunFileSchema, AGroupRunHoldsExactlyTheSchemasDatasetsWithTheirUnits) {
    TempDir dir;
    RunFileReader r(group_run(dir));
    std::set<std::string> in_file;
    for (const auto& p : r.dataset_paths()) in_file.insert(p);
    std::set<std::string> named;
    for (const rs::Dataset& d : rs::kDatasets) {
        named.insert(d.path);
        ASSERT_TRUE(r.has(d)) << d.path << " is missing";
        const std::string units =
            r.has_attr(d.path, rs::kUnits) ? r.attr_string(d.path, rs::kUnits) : std::string();
        EXPECT_EQ(units, d.units) << d.path;
    }
    EXPECT_EQ(in_file, named);
    for (const rs::Group& g : rs::kGroups) EXPECT_TRUE(r.has(g)) << g.path;
}

TEST(RunFileSchema, AGroupRunHoldsExactlyTheSchemasAttributes) {
    TempDir dir;
    RunFileReader r(group_run(dir));
    std::set<std::string> named, in_file;
    for (const rs::Attribute& a : rs::kAttributes) named.insert(attribute_path(a.object, a.name));
    named.erase(attribute_path(rs::root::failure.object, rs::root::failure.name));  // failed only
    std::vector<std::string> objects;
    for (const rs::Group& g : rs::kGroups) objects.push_back(g.path);
    for (const rs::Dataset& d : rs::kDatasets) objects.push_back(d.path);
    for (const auto& object : objects)
        for (const auto& name : r.attr_names(object))
            if (name != rs::kUnits) in_file.insert(attribute_path(object, name));
    EXPECT_EQ(in_file, named);
}

TEST(RunFileSchema, LeafNamesAreTheLastPathComponent) {
    EXPECT_STREQ(rs::kStatsBlocks.name(), "blocks");
    EXPECT_STREQ(rs::stats_hops::duration.name(), "duration_s");
    EXPECT_STREQ(rs::kScene.name(), "scene");
    EXPECT_STREQ(rs::kRoot.name(), "");
}
