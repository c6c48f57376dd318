// The run file is readable outside our code: h5py (Debian's python3-h5py)
// and h5dump (hdf5-tools) read the same values as our reader, the layout of
// docs/run-file.md, units as attributes, and a stored scene that loads.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>

#include "core/scene.hpp"
#include "runfile/reader.hpp"
#include "test_util.hpp"

using namespace bedload;
using namespace bedload::test;
using json = nlohmann::json;

namespace {

// A single-particle run of 20 s (3 blocks of 5 s after 1 s): 2001 frames of one particle.
std::string make_run(const TempDir& dir) {
    return run_config(dir, "table1_single.yaml", "run.h5",
                      {"run.t_end=20", "run.block=5", "run.spin_up=1"});
}

// The values of a dataset from h5dump's text, in storage order.
struct Dumped {
    std::vector<std::size_t> dims;
    std::vector<double> values;
    std::string text;  // the whole block, for messages
};

Dumped h5dump_dataset(const std::string& file, const std::string& dataset) {
    // -m %.17g prints every double exactly; -y drops the indices; -w 0 no line wrap.
    const Result r =
        run_program({"/usr/bin/h5dump", "-m", "%.17g", "-y", "-w", "0", "-d", dataset, file});
    EXPECT_EQ(r.exit_code, 0) << describe(r);
    Dumped d;
    d.text = r.out;
    std::smatch m;
    const std::regex space(R"(DATASPACE\s+SIMPLE \{ \( ([0-9, ]+) \))");
    if (std::regex_search(r.out, m, space)) {
        std::stringstream ss(m[1].str());
        for (std::string n; std::getline(ss, n, ',');) d.dims.push_back(std::stoul(n));
    }
    const auto data = r.out.find("DATA {");
    const auto end = r.out.find('}', data);
    if (data == std::string::npos || end == std::string::npos) return d;
    std::string body = r.out.substr(data + 6, end - data - 6);
    for (char& c : body)
        if (c == ',') c = ' ';
    std::stringstream ss(body);
    for (std::string tok; ss >> tok;) d.values.push_back(std::strtod(tok.c_str(), nullptr));
    return d;
}

// The single value of a scalar attribute, as h5dump prints it.
std::string h5dump_attribute(const std::string& file, const std::string& attribute) {
    const Result r = run_program({"/usr/bin/h5dump", "-m", "%.17g", "-a", attribute, file});
    EXPECT_EQ(r.exit_code, 0) << describe(r);
    const std::regex value(R"(DATA \{\s*(\(0\): )?([^\n]*)\n)");
    std::smatch m;
    if (!std::regex_search(r.out, m, value)) return "";
    std::string v = m[2];
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    return v;
}

}  // namespace

TEST(RunFileExternal, H5pyReadsWhatOurReaderReads) {
    TempDir dir;
    const std::string path = make_run(dir);
    const Result py = run_program(
        {kPython, (kSource / "tests" / "h5py_dump.py").string(), path, dir / "dump.json"});
    ASSERT_EQ(py.exit_code, 0) << describe(py);
    const json dump = json::parse(read_text(dir / "dump.json"));
    const json& attrs = dump["attributes"];
    const json& sets = dump["datasets"];

    EXPECT_EQ(attrs["/"]["schema"], "bedload-run/1");
    EXPECT_EQ(attrs["/"]["complete"], 1);
    EXPECT_EQ(attrs["/"]["status"], "complete");
    EXPECT_EQ(attrs["/"]["mode"], "single");
    EXPECT_FALSE(attrs["/"]["code_version"].get<std::string>().empty());
    EXPECT_EQ(attrs["/run"]["N"], 1);
    EXPECT_EQ(attrs["/run"]["dt_s"], 0.002);
    EXPECT_EQ(attrs["/run"]["steps"], 10000);

    // Trajectories: [F] times and [F, 1] states, a frame every 5 steps of 2 ms.
    const std::size_t frames = 20 / 0.01 + 1;
    EXPECT_EQ(sets["/trajectories/t"]["shape"], json::array({frames}));
    for (const char* v : {"x", "y", "u", "v"}) {
        const json& ds = sets[std::string("/trajectories/") + v];
        EXPECT_EQ(ds["shape"], json::array({frames, 1})) << v;
        EXPECT_EQ(ds["dtype"], "float64") << v;
    }
    EXPECT_EQ(sets["/trajectories/particles"]["data"], json::array({0}));
    // Units as attributes.
    EXPECT_EQ(attrs["/trajectories/t"]["units"], "s");
    EXPECT_EQ(attrs["/trajectories/x"]["units"], "m");
    EXPECT_EQ(attrs["/trajectories/y"]["units"], "m");
    EXPECT_EQ(attrs["/trajectories/u"]["units"], "m/s");
    EXPECT_EQ(attrs["/trajectories/v"]["units"], "m/s");
    EXPECT_EQ(attrs["/events/t"]["units"], "s");
    EXPECT_EQ(attrs["/stats/u_mean"]["units"], "m/s");
    EXPECT_TRUE(attrs["/trajectories/x"].contains("L_m"));
    EXPECT_TRUE(attrs["/trajectories/x"]["L_m"].is_null());  // NaN: single runs have no L

    // Physics a reader can check: centres never below the lowest contact level
    // (d/2 - (1 - cos 30 deg) d between touching grains), the first frame a pick-up.
    const auto& y = sets["/trajectories/y"]["data"];
    for (const auto& yk : y) EXPECT_GE(yk.get<double>(), 0.004 * (0.5 - 0.134)) << yk;
    EXPECT_EQ(y[0], 0.002);
    const auto& t = sets["/trajectories/t"]["data"];
    for (std::size_t k = 0; k < frames; ++k) EXPECT_EQ(t[k].get<double>(), double(5 * k) * 0.002);

    // Every dataset h5py found, our reader reads to the same bits (NaN as null).
    RunFileReader r(path);
    std::size_t compared = 0;
    for (const auto& [name, ds] : sets.items()) {
        if (name == "/scene") continue;
        const auto mine = r.doubles(name);
        ASSERT_EQ(mine.size(), ds["data"].size()) << name;
        for (std::size_t k = 0; k < mine.size(); ++k) {
            if (std::isnan(mine[k]))
                EXPECT_TRUE(ds["data"][k].is_null()) << name << "[" << k << "]";
            else
                EXPECT_EQ(ds["data"][k].get<double>(), mine[k]) << name << "[" << k << "]";
        }
        ++compared;
    }
    EXPECT_GE(compared, 20u);

    // The stored scene is the effective scene: it loads, with the --set values in it.
    const Scene s = load_scene_text(sets["/scene"]["data"].get<std::string>(), "h5py:/scene");
    EXPECT_EQ(s.name, "table1-single");
    EXPECT_EQ(s.run.t_end, 20.0);
    EXPECT_EQ(s.run.block, 5.0);
    EXPECT_EQ(s.run.seed, 1u);
    EXPECT_EQ(emit_scene(s), sets["/scene"]["data"].get<std::string>());
}

TEST(RunFileExternal, H5dumpReadsWhatOurReaderReads) {
    TempDir dir;
    const std::string path = make_run(dir);
    RunFileReader r(path);
    const std::size_t frames = 2001;
    for (const char* name :
         {"/trajectories/x", "/trajectories/y", "/trajectories/u", "/trajectories/v"}) {
        const Dumped d = h5dump_dataset(path, name);
        EXPECT_EQ(d.dims, (std::vector<std::size_t>{frames, 1})) << d.text.substr(0, 300);
        const auto mine = r.doubles(name);
        ASSERT_EQ(d.values.size(), mine.size()) << name;
        for (std::size_t k = 0; k < mine.size(); ++k) ASSERT_EQ(d.values[k], mine[k]) << name;
    }
    const Dumped t = h5dump_dataset(path, "/trajectories/t");
    EXPECT_EQ(t.dims, (std::vector<std::size_t>{frames}));
    ASSERT_EQ(t.values.size(), frames);
    EXPECT_EQ(t.values.back(), 20.0);
    const Dumped pdf = h5dump_dataset(path, "/stats/existence_pdf");
    double integral = 0;
    for (double p : pdf.values) integral += p * 0.25;  // bins of stats.bin_width_d
    EXPECT_NEAR(integral, 1.0, 1e-9);

    EXPECT_EQ(h5dump_attribute(path, "/trajectories/x/units"), "m");
    EXPECT_EQ(h5dump_attribute(path, "/trajectories/v/units"), "m/s");
    EXPECT_EQ(h5dump_attribute(path, "/schema"), "bedload-run/1");
    EXPECT_EQ(h5dump_attribute(path, "/complete"), "1");
    EXPECT_EQ(h5dump_attribute(path, "/run/N"), "1");
    EXPECT_EQ(h5dump_attribute(path, "/run/dt_s"), "0.002");
    EXPECT_EQ(std::stoll(h5dump_attribute(path, "/counts/bed_impacts")),
              r.attr_int("/counts", "bed_impacts"));
}
