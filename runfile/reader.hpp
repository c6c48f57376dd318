// The one reader of run files (layout: runfile/schema.hpp, docs/run-file.md), used by
// `inspect`, `run RUN.h5`, the renderer and the report. It reads complete and incomplete
// files alike, and checks what it reads against the schema: every object it is asked for
// is present, holds what the schema says (numbers, integers, text), has the schema's
// rank, and the datasets that belong together agree (trajectories [F, M] with t [F] and
// particles [M]; event columns of one length; particle ids in [0, N)). Anything else
// throws InputError, one line naming the file and the object: a damaged file never
// reaches a caller as an H5::Exception, an out-of-range index or a wrong size.
#pragma once
#include <H5Cpp.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "runfile/schema.hpp"

namespace bedload {

struct Trajectories {
    std::vector<double> t;           // [F]
    std::vector<int> particles;      // [M] ids
    std::vector<double> x, y, u, v;  // [F * M], row-major by frame
    std::size_t frames() const { return t.size(); }
    std::size_t count() const { return particles.size(); }
};

struct EventLog {
    std::vector<double> t, x, y;
    std::vector<std::uint8_t> kind;
    std::vector<std::int32_t> i, j;
    std::size_t size() const { return t.size(); }
};

class RunFileReader {
  public:
    using Group = run_schema::Group;
    using Dataset = run_schema::Dataset;
    using Attribute = run_schema::Attribute;

    explicit RunFileReader(const std::string& path);
    // A file already open (one held in memory, say); `name` stands for it in messages.
    RunFileReader(const std::string& name, H5::H5File file);

    const std::string& path() const { return path_; }
    std::string scene_yaml();
    bool complete();
    std::string status();

    // By path: any object of the file.
    bool has(const std::string& object_path);
    std::vector<double> doubles(const std::string& dataset_path);
    std::vector<std::int64_t> integers(const std::string& dataset_path);
    std::vector<std::size_t> shape(const std::string& dataset_path);
    // A numeric dataset's element type: its class (H5T_INTEGER, H5T_FLOAT), size in bytes
    // and, for integers, whether it is signed.
    struct ElementType {
        H5T_class_t type_class;
        std::size_t bytes;
        bool is_signed;
    };
    ElementType element_type(const std::string& dataset_path);
    double attr_double(const std::string& object_path, const std::string& name);
    std::int64_t attr_int(const std::string& object_path, const std::string& name);
    std::string attr_string(const std::string& object_path, const std::string& name);
    bool has_attr(const std::string& object_path, const std::string& name);
    std::vector<std::string> attr_names(const std::string& object_path);  // group or dataset
    // Every attribute of a group or dataset that holds one number or one text, in one pass
    // over the object (numbers as doubles); the others are left out. Nothing when the
    // object is missing.
    struct Attributes {
        std::map<std::string, double> numbers;
        std::map<std::string, std::string> texts;
    };
    Attributes attributes(const std::string& object_path);
    // Every dataset's path, depth first in the file's link order.
    std::vector<std::string> dataset_paths();

    // By the schema's names.
    bool has(const Group& g) { return g.path == std::string("/") || has(std::string(g.path)); }
    bool has(const Dataset& d) { return has(std::string(d.path)); }
    bool has(const Attribute& a) { return has_attr(a.object, a.name); }
    // The dataset's values, checked to hold what `d` says and to have its rank.
    std::vector<double> doubles(const Dataset& d);
    std::vector<std::int64_t> integers(const Dataset& d);
    std::vector<std::size_t> shape(const Dataset& d);
    double number(const Attribute& a) { return attr_double(a.object, a.name); }
    std::int64_t integer(const Attribute& a) { return attr_int(a.object, a.name); }
    std::string text(const Attribute& a) { return attr_string(a.object, a.name); }
    std::vector<std::string> attr_names(const Group& g) { return attr_names(std::string(g.path)); }
    Attributes attributes(const Group& g) { return attributes(std::string(g.path)); }

    // The stored particles' ids: unique, each in [0, N).
    std::vector<int> particle_ids();
    // /run@N, the run's particle count, in [1, 2^31 - 1].
    std::size_t particle_count();

    // Rows [first, first + rows) of a [F, M] trajectory column, as doubles.
    void frames(const Dataset& column, std::size_t first, std::size_t rows, std::size_t m,
                std::vector<double>& into);
    // Rows [first, first + rows) of a one-dimensional column (a pick-up run's ragged
    // trajectories), as doubles.
    void rows(const Dataset& column, std::size_t first, std::size_t rows,
              std::vector<double>& into);
    // Frames with t in [t0, t1].
    Trajectories trajectories(double t0 = -1e300, double t1 = 1e300);
    EventLog events();

  private:
    // Throws "FILE: OBJECT WHAT (a damaged run file)".
    [[noreturn]] void damaged(const std::string& object, const std::string& what) const;
    H5::DataSet open_dataset(const std::string& p);
    H5::Attribute open_attribute(const std::string& object, const std::string& name);
    // The dataset's extent, checked to have `rank` dimensions (any rank when negative).
    std::vector<std::size_t> extent(const H5::DataSet& ds, const std::string& p, int rank);
    // The values of a dataset that holds numbers (integers only, when `integer`).
    template <class T>
    std::vector<T> values(const std::string& p, int rank, bool integer);
    // The shortest length of the event columns (all of them in a complete file).
    std::size_t event_rows();

    std::string path_;
    H5::H5File file_;
};

}  // namespace bedload
