// The run-file harness: a seed run file (tests/fuzz/run_files/), edited in memory by the
// program, its image opened read-only in memory and read as inspect, render and report
// read it: opened, its scene loaded, then every dataset and attribute an edit may have
// changed by every kind of read, and always the particle ids, the trajectories and the
// events, which must agree with themselves (columns of one size, ids in [0, N)).
#include <H5Cpp.h>
#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "core/scene.hpp"
#include "runfile/reader.hpp"
#include "tests/fuzz/file_image.hpp"
#include "tests/fuzz/harness.hpp"
#include "tests/fuzz/one_line.hpp"
#include "tests/fuzz/run_file_edits.hpp"

namespace bedload::fuzz {

namespace {

// The edited file's name in the reader's messages.
constexpr const char* kName = "edited.h5";

std::vector<SeedFile> load_seeds() {
    std::vector<std::filesystem::path> paths;
    for (const auto& e : std::filesystem::directory_iterator(BEDLOAD_FUZZ_RUN_FILES))
        if (e.path().extension() == ".h5") paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());
    std::vector<SeedFile> seeds;
    for (const auto& p : paths) {
        std::ifstream in(p, std::ios::binary);
        seeds.push_back(seed_file(std::vector<char>(std::istreambuf_iterator<char>(in),
                                                    std::istreambuf_iterator<char>())));
    }
    if (seeds.empty()) broken("no seed run files in " BEDLOAD_FUZZ_RUN_FILES);
    return seeds;
}

// The edited image opened read-only where it lies, as a file on disk is opened.
H5::H5File open_image(const std::vector<char>& image) {
    static ImageMemory memory;
    const hid_t fapl = memory.access_list(image, false);
    const H5::FileAccPropList access(fapl);
    H5Pclose(fapl);
    return H5::H5File(kName, H5F_ACC_RDONLY, H5::FileCreatPropList::DEFAULT, access);
}

// A read the reader may refuse, with an InputError of one line naming the object
// (runfile/reader.hpp): never an H5::Exception, an out-of-range index or a wrong size.
template <class F>
void refusable(F&& read) {
    expect_one_line_error(read);
}

void read_attributes(RunFileReader& r, const std::string& object) {
    std::vector<std::string> names;
    refusable([&] { names = r.attr_names(object); });
    refusable([&] { r.attributes(object); });
    for (const auto& name : names) {
        refusable([&] { r.has_attr(object, name); });
        refusable([&] { r.attr_double(object, name); });
        refusable([&] { r.attr_int(object, name); });
        refusable([&] { r.attr_string(object, name); });
    }
}

// What the reader returns agrees with itself: the render and the report index with it.
void check_trajectories(const Trajectories& tr, std::size_t n) {
    const std::size_t cells = tr.frames() * tr.count();
    for (const auto* column : {&tr.x, &tr.y, &tr.u, &tr.v})
        if (tr.count() > 0 && tr.frames() > 0 && column->size() != cells)
            broken("a trajectory column of " + std::to_string(column->size()) + " values for " +
                   std::to_string(tr.frames()) + " frames of " + std::to_string(tr.count()));
    for (const int id : tr.particles)
        if (id < 0 || std::size_t(id) >= n) broken("a stored particle id out of [0, N)");
}

void check_events(const EventLog& ev, std::size_t n) {
    const std::size_t rows = ev.size();
    if (ev.x.size() != rows || ev.y.size() != rows || ev.kind.size() != rows ||
        ev.i.size() != rows || ev.j.size() != rows)
        broken("event columns of different lengths");
    for (std::size_t k = 0; k < rows; ++k)
        if (ev.i[k] < 0 || std::size_t(ev.i[k]) >= n || ev.j[k] < -1 ||
            (ev.j[k] >= 0 && std::size_t(ev.j[k]) >= n))
            broken("an event's particle id out of [0, N)");
}

// Whether `object` may read otherwise than in the seed: nothing was edited (the seed is
// read in full), or an edit chose it, a group above it (not the root, whose edits are its
// attributes') or an object below it. Every other object reads as in the seed, which the
// unedited inputs read in full.
bool edited(const std::set<std::string>& edits, const std::string& object) {
    if (edits.empty()) return true;
    for (const auto& e : edits) {
        const auto& [shorter, longer] =
            e.size() < object.size() ? std::tie(e, object) : std::tie(object, e);
        if (longer.compare(0, shorter.size(), shorter) == 0 &&
            (longer.size() == shorter.size() || longer[shorter.size()] == '/'))
            return true;
    }
    return false;
}

void read_schema(RunFileReader& r, const std::set<std::string>& edits) {
    namespace rs = run_schema;
    std::size_t n = 0;
    refusable([&] { n = r.particle_count(); });
    refusable([&] {
        auto ids = r.particle_ids();
        for (const int id : ids)
            if (id < 0 || (n > 0 && std::size_t(id) >= n)) broken("particle_ids out of [0, N)");
        std::sort(ids.begin(), ids.end());
        if (std::adjacent_find(ids.begin(), ids.end()) != ids.end())
            broken("particle_ids not unique");
    });
    for (const auto& d : {rs::trajectories::t, rs::trajectories::particles, rs::trajectories::x,
                          rs::events::t, rs::events::kind, rs::events::i, rs::stats::u_mean,
                          rs::stats_blocks::existence_pdf, rs::stats_hops::duration}) {
        if (!edited(edits, d.path)) continue;
        refusable([&] { r.shape(d); });
        refusable([&] { r.doubles(d); });
        refusable([&] { r.integers(d); });
    }
    if (n == 0) return;  // the ids' range is unknown: no consistency to check
    refusable([&] { check_trajectories(r.trajectories(), n); });
    refusable([&] { check_trajectories(r.trajectories(0.0, 0.05), n); });
    refusable([&] { check_events(r.events(), n); });
}

// The reads of inspect, render and report: what an edit may have changed by every kind of
// read (by path, and as the schema names it), and every time the reads that join datasets
// (particle ids, trajectories, events).
void read_edited(const std::vector<char>& image, const std::set<std::string>& edits) {
    const std::string path = kName;
    std::unique_ptr<RunFileReader> reader;
    refusable([&] {
        H5::H5File file;
        try {
            file = open_image(image);
        } catch (const H5::Exception&) {
            throw InputError(path + ": not an HDF5 file");
        }
        reader = std::make_unique<RunFileReader>(path, file);
    });
    if (!reader) return;
    RunFileReader& r = *reader;
    if (edited(edits, run_schema::kScene.path))
        refusable([&] { load_scene_text(r.scene_yaml(), path + ":/scene"); });
    refusable([&] { r.complete(); });
    refusable([&] { r.status(); });
    std::vector<std::string> datasets;
    refusable([&] { datasets = r.dataset_paths(); });
    for (const auto& d : datasets) {
        if (!edited(edits, d)) continue;
        refusable([&] { r.shape(d); });
        refusable([&] { r.doubles(d); });
        refusable([&] { r.integers(d); });
        read_attributes(r, d);
    }
    for (const char* group : {"/", "/run", "/trajectories", "/events", "/stats", "/stats/blocks",
                              "/stats/hops", "/prerun", "/counts", "/checks", "/timing"})
        if (edited(edits, group)) read_attributes(r, group);
    read_schema(r, edits);
}

}  // namespace

void run_file(const std::uint8_t* data, std::size_t size) {
    static const std::vector<SeedFile> seeds = [] {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        H5::Exception::dontPrint();
        H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
        return load_seeds();
    }();
    static std::vector<char> image;
    static std::set<std::string> edits;
    Program program(data, size);
    edit_image(seeds[program.pick(seeds.size())], program, image, edits);
    read_edited(image, edits);
}

}  // namespace bedload::fuzz
