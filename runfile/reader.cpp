#include "runfile/reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <utility>

namespace bedload {

namespace rs = run_schema;

namespace {

H5::H5File open_file(const std::string& path) {
    H5::Exception::dontPrint();
    if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such file", path));
    try {
        return H5::H5File(path, H5F_ACC_RDONLY);
    } catch (const H5::Exception&) {
        throw InputError(fmt::format("{}: not an HDF5 file", path));
    }
}

}  // namespace

RunFileReader::RunFileReader(const std::string& path) : RunFileReader(path, open_file(path)) {}

RunFileReader::RunFileReader(const std::string& name, H5::H5File file)
    : path_(name), file_(std::move(file)) {
    H5::Exception::dontPrint();
    std::string schema;
    try {
        schema = text(rs::root::schema);
    } catch (const std::exception&) {
    }
    if (schema != rs::kSchema)
        throw InputError(
            fmt::format("{}: not a bedload run file (no schema '{}')", name, rs::kSchema));
}

bool RunFileReader::has(const std::string& p) {
    return H5Lexists(file_.getId(), p.c_str(), H5P_DEFAULT) > 0 &&
           H5Oexists_by_name(file_.getId(), p.c_str(), H5P_DEFAULT) > 0;
}

bool RunFileReader::has_attr(const std::string& obj, const std::string& name) {
    if (obj != "/" && !has(obj)) return false;
    return H5Aexists_by_name(file_.getId(), obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {

std::string attribute_name(const std::string& obj, const std::string& name) {
    return (obj == "/" ? "" : obj) + "@" + name;
}

const char* holding(H5T_class_t c) {
    switch (c) {
        case H5T_INTEGER:
            return "integers";
        case H5T_FLOAT:
            return "floating-point numbers";
        case H5T_STRING:
            return "text";
        case H5T_COMPOUND:
            return "compound values";
        case H5T_ENUM:
            return "enumerated values";
        case H5T_ARRAY:
            return "arrays";
        default:
            return "values of another type";
    }
}

bool is_number(H5T_class_t c) {
    return c == H5T_INTEGER || c == H5T_FLOAT;
}

std::string shape_text(const std::vector<std::size_t>& dims) {
    if (dims.empty()) return "a scalar";
    std::string out = "[";
    for (std::size_t k = 0; k < dims.size(); ++k) out += (k ? ", " : "") + std::to_string(dims[k]);
    return out + "]";
}

// How many values an attribute holds, where it must hold one ("" when it does).
std::string not_one_value(const H5::Attribute& a) {
    const hid_t space = H5Aget_space(a.getId());
    const hssize_t points = H5Sget_simple_extent_npoints(space);
    const bool null = H5Sget_simple_extent_type(space) == H5S_NULL;
    H5Sclose(space);
    if (!null && points == 1) return "";
    return fmt::format("holds {} values where one belongs", std::max<hssize_t>(points, 0));
}

// The one value of a text attribute or dataset, read by `read` into the file's own string
// type; empty for a null variable-length string. Throws a reason, without the object's
// name. (The C++ API's string reads take one pointer whatever the extent, and strlen a
// null variable-length string: a damaged file crashes them.)
template <class Read>
std::string one_text(hid_t type, hid_t space, Read&& read) {
    const hssize_t points = H5Sget_simple_extent_npoints(space);
    if (H5Sget_simple_extent_type(space) == H5S_NULL || points != 1)
        throw std::runtime_error(
            fmt::format("holds {} values where one text belongs", std::max<hssize_t>(points, 0)));
    if (H5Tis_variable_str(type) > 0) {
        char* text = nullptr;
        if (read(type, static_cast<void*>(&text)) < 0) throw std::runtime_error("cannot be read");
        std::string out = text ? text : "";
        H5free_memory(text);
        return out;
    }
    std::string out(H5Tget_size(type), '\0');
    if (read(type, static_cast<void*>(out.data())) < 0) throw std::runtime_error("cannot be read");
    return out.substr(0, out.find('\0'));
}

void list_datasets(H5::Group grp, const std::string& prefix, std::vector<std::string>& out) {
    for (hsize_t i = 0; i < grp.getNumObjs(); ++i) {
        const std::string name = grp.getObjnameByIdx(i);
        const std::string path = prefix + "/" + name;
        const H5G_obj_t type = grp.getObjTypeByIdx(i);
        if (type == H5G_GROUP)
            list_datasets(grp.openGroup(name), path, out);
        else if (type == H5G_DATASET)
            out.push_back(path);
    }
}

}  // namespace

void RunFileReader::damaged(const std::string& object, const std::string& what) const {
    throw InputError(fmt::format("{}: {} {} (a damaged run file)", path_, object, what));
}

H5::DataSet RunFileReader::open_dataset(const std::string& p) {
    // One lookup where the dataset is there (most reads); the checks below say why not.
    if (const hid_t id = H5Dopen2(file_.getId(), p.c_str(), H5P_DEFAULT); id >= 0) {
        H5::DataSet ds(id);  // takes its own reference to the id
        H5Dclose(id);
        return ds;
    }
    if (!has(p)) damaged(p, "is missing");
    try {
        if (file_.childObjType(p) != H5O_TYPE_DATASET) damaged(p, "is not a dataset");
        return file_.openDataSet(p);
    } catch (const H5::Exception& e) {
        damaged(p, "cannot be opened (" + e.getDetailMsg() + ")");
    }
}

H5::Attribute RunFileReader::open_attribute(const std::string& obj, const std::string& name) {
    const std::string what = attribute_name(obj, name);
    if (!has_attr(obj, name)) damaged(what, "is missing");
    const hid_t id =
        H5Aopen_by_name(file_.getId(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) damaged(what, "cannot be opened");
    H5::Attribute a(id);  // takes its own reference to the id
    H5Aclose(id);
    try {
        if (a.getSpace().getSimpleExtentNpoints() != 1)
            damaged(what,
                    fmt::format("holds {} values, not one", a.getSpace().getSimpleExtentNpoints()));
    } catch (const H5::Exception& e) {
        damaged(what, "cannot be read (" + e.getDetailMsg() + ")");
    }
    return a;
}

std::vector<std::size_t> RunFileReader::extent(const H5::DataSet& ds, const std::string& p,
                                               int rank) {
    std::vector<std::size_t> dims;
    try {
        const H5::DataSpace sp = ds.getSpace();
        if (sp.getSimpleExtentType() == H5S_NULL) damaged(p, "has no extent");
        std::vector<hsize_t> d(std::size_t(sp.getSimpleExtentNdims()));
        sp.getSimpleExtentDims(d.data());
        dims.assign(d.begin(), d.end());
    } catch (const H5::Exception& e) {
        damaged(p, "cannot be read (" + e.getDetailMsg() + ")");
    }
    if (rank >= 0 && dims.size() != std::size_t(rank))
        damaged(p, fmt::format("has shape {} where a {} belongs", shape_text(dims),
                               rank == 0 ? "scalar" : fmt::format("rank-{} array", rank)));
    return dims;
}

template <class T>
std::vector<T> RunFileReader::values(const std::string& p, int rank, bool integer) {
    H5::DataSet ds = open_dataset(p);
    const H5T_class_t c = ds.getTypeClass();
    if (integer ? c != H5T_INTEGER : !is_number(c))
        damaged(p, fmt::format("holds {} where {} belong", holding(c),
                               integer ? "integers" : "numbers"));
    std::size_t n = 1;
    for (const std::size_t d : extent(ds, p, rank)) n *= d;
    try {
        std::vector<T> out(n);
        const H5::PredType& type =
            integer ? H5::PredType::NATIVE_INT64 : H5::PredType::NATIVE_DOUBLE;
        if (n) ds.read(out.data(), type);
        return out;
    } catch (const H5::Exception& e) {
        damaged(p, "cannot be read (" + e.getDetailMsg() + ")");
    } catch (const std::bad_alloc&) {
        damaged(p, fmt::format("has {} values, more than memory holds", n));
    }
}

double RunFileReader::attr_double(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attribute(obj, name);
    const H5T_class_t c = a.getTypeClass();
    if (!is_number(c))
        damaged(attribute_name(obj, name),
                fmt::format("holds {} where a number belongs", holding(c)));
    if (const std::string why = not_one_value(a); !why.empty())
        damaged(attribute_name(obj, name), why);
    double v = 0;
    try {
        a.read(H5::PredType::NATIVE_DOUBLE, &v);
    } catch (const H5::Exception& e) {
        damaged(attribute_name(obj, name), "cannot be read (" + e.getDetailMsg() + ")");
    }
    return v;
}
std::int64_t RunFileReader::attr_int(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attribute(obj, name);
    const H5T_class_t c = a.getTypeClass();
    if (c != H5T_INTEGER)
        damaged(attribute_name(obj, name),
                fmt::format("holds {} where an integer belongs", holding(c)));
    if (const std::string why = not_one_value(a); !why.empty())
        damaged(attribute_name(obj, name), why);
    std::int64_t v = 0;
    try {
        a.read(H5::PredType::NATIVE_INT64, &v);
    } catch (const H5::Exception& e) {
        damaged(attribute_name(obj, name), "cannot be read (" + e.getDetailMsg() + ")");
    }
    return v;
}
std::string RunFileReader::attr_string(const std::string& obj, const std::string& name) {
    H5::Attribute a = open_attribute(obj, name);
    const H5T_class_t c = a.getTypeClass();
    if (c != H5T_STRING)
        damaged(attribute_name(obj, name), fmt::format("holds {} where text belongs", holding(c)));
    const hid_t type = H5Aget_type(a.getId()), space = H5Aget_space(a.getId());
    try {
        std::string v =
            one_text(type, space, [&](hid_t t, void* into) { return H5Aread(a.getId(), t, into); });
        H5Sclose(space), H5Tclose(type);
        return v;
    } catch (const std::runtime_error& e) {
        H5Sclose(space), H5Tclose(type);
        damaged(attribute_name(obj, name), e.what());
    }
}
std::vector<std::string> RunFileReader::attr_names(const std::string& obj) {
    const auto names_of = [](const H5::H5Object& o) {
        std::vector<std::string> names;
        for (int k = 0; k < o.getNumAttrs(); ++k)
            names.push_back(o.openAttribute(std::uint32_t(k)).getName());
        return names;
    };
    if (obj != "/" && !has(obj)) damaged(obj, "is missing");
    try {
        if (obj != "/" && file_.childObjType(obj) == H5O_TYPE_DATASET)
            return names_of(file_.openDataSet(obj));
        return names_of(file_.openGroup(obj));
    } catch (const H5::Exception& e) {
        damaged(obj, "cannot be read (" + e.getDetailMsg() + ")");
    }
}

RunFileReader::Attributes RunFileReader::attributes(const std::string& obj) {
    Attributes out;
    if (obj != "/" && !has(obj)) return out;
    const hid_t o = H5Oopen(file_.getId(), obj.c_str(), H5P_DEFAULT);
    if (o < 0) return out;
    H5O_info_t info{};
    const hsize_t count =
        H5Oget_info2(o, &info, H5O_INFO_NUM_ATTRS) < 0 ? 0 : hsize_t(info.num_attrs);
    for (hsize_t k = 0; k < count; ++k) {
        const hid_t a =
            H5Aopen_by_idx(o, ".", H5_INDEX_NAME, H5_ITER_INC, k, H5P_DEFAULT, H5P_DEFAULT);
        if (a < 0) continue;
        const ssize_t length = H5Aget_name(a, 0, nullptr);
        std::string name(std::size_t(std::max<ssize_t>(length, 0)), '\0');
        if (length > 0) H5Aget_name(a, std::size_t(length) + 1, name.data());
        const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
        const H5T_class_t c = H5Tget_class(type);
        const bool one = H5Sget_simple_extent_type(space) != H5S_NULL &&
                         H5Sget_simple_extent_npoints(space) == 1;
        if (one && is_number(c)) {
            double v = 0;
            if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0) out.numbers[name] = v;
        } else if (one && c == H5T_STRING) {
            try {
                out.texts[name] =
                    one_text(type, space, [&](hid_t t, void* into) { return H5Aread(a, t, into); });
            } catch (const std::runtime_error&) {  // unreadable: left out
            }
        }
        H5Sclose(space), H5Tclose(type), H5Aclose(a);
    }
    H5Oclose(o);
    return out;
}

std::vector<std::string> RunFileReader::dataset_paths() {
    std::vector<std::string> out;
    try {
        list_datasets(file_.openGroup("/"), "", out);
    } catch (const H5::Exception& e) {
        damaged("/", "cannot be listed (" + e.getDetailMsg() + ")");
    }
    return out;
}

std::string RunFileReader::scene_yaml() {
    if (!has(rs::kScene)) throw InputError(fmt::format("{}: the run file holds no scene", path_));
    H5::DataSet ds = open_dataset(rs::kScene.path);
    const H5T_class_t c = ds.getTypeClass();
    if (c != H5T_STRING)
        damaged(rs::kScene.path, fmt::format("holds {} where text belongs", holding(c)));
    extent(ds, rs::kScene.path, 0);
    const hid_t type = H5Dget_type(ds.getId()), space = H5Dget_space(ds.getId());
    try {
        std::string yaml = one_text(type, space, [&](hid_t t, void* into) {
            return H5Dread(ds.getId(), t, H5S_ALL, H5S_ALL, H5P_DEFAULT, into);
        });
        H5Sclose(space), H5Tclose(type);
        return yaml;
    } catch (const std::runtime_error& e) {
        H5Sclose(space), H5Tclose(type);
        damaged(rs::kScene.path, e.what());
    }
}

bool RunFileReader::complete() {
    return has(rs::root::complete) && integer(rs::root::complete) != 0;
}
std::string RunFileReader::status() {
    return has(rs::root::status) ? text(rs::root::status) : "unknown";
}

std::vector<std::size_t> RunFileReader::shape(const std::string& p) {
    return extent(open_dataset(p), p, -1);
}
std::vector<std::size_t> RunFileReader::shape(const Dataset& d) {
    return extent(open_dataset(d.path), d.path, d.rank);
}

RunFileReader::ElementType RunFileReader::element_type(const std::string& p) {
    H5::DataSet ds = file_.openDataSet(p);
    const H5::DataType type = ds.getDataType();
    const H5T_class_t c = type.getClass();
    const bool is_signed = c == H5T_INTEGER && ds.getIntType().getSign() != H5T_SGN_NONE;
    return {c, type.getSize(), is_signed};
}

std::vector<double> RunFileReader::doubles(const std::string& p) {
    return values<double>(p, -1, false);
}
std::vector<std::int64_t> RunFileReader::integers(const std::string& p) {
    return values<std::int64_t>(p, -1, true);
}
std::vector<double> RunFileReader::doubles(const Dataset& d) {
    if (d.holds == rs::Holds::text) damaged(d.path, "holds text, not numbers");
    return values<double>(d.path, d.rank, false);
}
std::vector<std::int64_t> RunFileReader::integers(const Dataset& d) {
    return values<std::int64_t>(d.path, d.rank, true);
}

std::size_t RunFileReader::particle_count() {
    const std::int64_t n = integer(rs::run::N);
    // A pick-up run's N is the count of ids it issued, 0 when nothing was picked up.
    const std::int64_t lowest = has(rs::kPickup) ? 0 : 1;
    if (n < lowest || n > INT32_MAX)
        damaged(attribute_name(rs::run::N.object, rs::run::N.name),
                fmt::format("= {} is outside [{}, {}]", n, lowest, INT32_MAX));
    return std::size_t(n);
}

std::vector<int> RunFileReader::particle_ids() {
    namespace tr = rs::trajectories;
    const auto stored = integers(tr::particles);
    const std::int64_t n = has(rs::run::N) ? std::int64_t(particle_count()) : INT32_MAX;
    std::vector<int> ids;
    ids.reserve(stored.size());
    for (const std::int64_t id : stored) {
        if (id < 0 || id >= n)
            damaged(tr::particles.path, fmt::format("holds the id {}, outside [0, N = {})", id, n));
        ids.push_back(int(id));
    }
    std::vector<int> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end())
        damaged(tr::particles.path, fmt::format("holds the id {} twice", *twice));
    return ids;
}

void RunFileReader::frames(const Dataset& column, std::size_t first, std::size_t rows,
                           std::size_t m, std::vector<double>& into) {
    H5::DataSet ds = open_dataset(column.path);
    const H5T_class_t c = ds.getTypeClass();
    if (!is_number(c))
        damaged(column.path, fmt::format("holds {} where numbers belong", holding(c)));
    const auto dims = extent(ds, column.path, 2);
    if (dims[1] != m || dims[0] < first + rows)
        damaged(column.path, fmt::format("has shape {} where [>= {}, {}] belongs", shape_text(dims),
                                         first + rows, m));
    try {
        H5::DataSpace fs = ds.getSpace();
        hsize_t start[2] = {first, 0}, count[2] = {rows, m};
        fs.selectHyperslab(H5S_SELECT_SET, count, start);
        H5::DataSpace ms(2, count);
        into.resize(rows * m);
        if (rows && m) ds.read(into.data(), H5::PredType::NATIVE_DOUBLE, ms, fs);
    } catch (const H5::Exception& e) {
        damaged(column.path, "cannot be read (" + e.getDetailMsg() + ")");
    }
}

void RunFileReader::rows(const Dataset& column, std::size_t first, std::size_t rows,
                         std::vector<double>& into) {
    H5::DataSet ds = open_dataset(column.path);
    const H5T_class_t c = ds.getTypeClass();
    if (!is_number(c))
        damaged(column.path, fmt::format("holds {} where numbers belong", holding(c)));
    const auto dims = extent(ds, column.path, 1);
    if (dims[0] < first + rows)
        damaged(column.path,
                fmt::format("has shape {} where [>= {}] belongs", shape_text(dims), first + rows));
    try {
        H5::DataSpace fs = ds.getSpace();
        hsize_t start[1] = {first}, count[1] = {rows};
        fs.selectHyperslab(H5S_SELECT_SET, count, start);
        H5::DataSpace ms(1, count);
        into.resize(rows);
        if (rows) ds.read(into.data(), H5::PredType::NATIVE_DOUBLE, ms, fs);
    } catch (const H5::Exception& e) {
        damaged(column.path, "cannot be read (" + e.getDetailMsg() + ")");
    }
}

Trajectories RunFileReader::trajectories(double t0, double t1) {
    namespace tr = rs::trajectories;
    Trajectories out;
    if (!has(tr::t)) return out;
    const auto t_all = doubles(tr::t);
    for (std::size_t k = 1; k < t_all.size(); ++k)
        if (!(t_all[k] >= t_all[k - 1]))
            damaged(tr::t.path, fmt::format("is not increasing at frame {}", k));
    std::size_t first = 0;
    while (first < t_all.size() && t_all[first] < t0) ++first;
    std::size_t last = first;
    while (last < t_all.size() && t_all[last] <= t1) ++last;
    out.t.assign(t_all.begin() + std::ptrdiff_t(first), t_all.begin() + std::ptrdiff_t(last));
    out.particles = particle_ids();
    const std::size_t rows = last - first, cols = out.particles.size();
    for (const Dataset& column : {tr::x, tr::y, tr::u, tr::v}) {
        const auto dims = shape(column);
        const bool fits =
            dims[1] == cols && (complete() ? dims[0] == t_all.size() : dims[0] >= t_all.size());
        if (!fits)
            damaged(column.path, fmt::format("has shape {} where [F, M] = [{}, {}] belongs "
                                             "(/trajectories/t and /trajectories/particles)",
                                             shape_text(dims), t_all.size(), cols));
    }
    if (rows == 0 || cols == 0) return out;
    frames(tr::x, first, rows, cols, out.x);
    frames(tr::y, first, rows, cols, out.y);
    frames(tr::u, first, rows, cols, out.u);
    frames(tr::v, first, rows, cols, out.v);
    return out;
}

std::size_t RunFileReader::event_rows() {
    namespace ev = rs::events;
    const Dataset columns[] = {ev::t, ev::x, ev::y, ev::kind, ev::i, ev::j};
    std::size_t shortest = SIZE_MAX, longest = 0;
    for (const Dataset& d : columns) {
        const std::size_t n = shape(d)[0];
        shortest = std::min(shortest, n);
        longest = std::max(longest, n);
    }
    // A killed run may stop between the columns' appends; a finished one never does.
    if (shortest != longest && complete())
        damaged(rs::kEvents.path,
                fmt::format("has columns of different lengths ({} to {})", shortest, longest));
    return shortest;
}

EventLog RunFileReader::events() {
    namespace ev = rs::events;
    EventLog log;
    if (!has(ev::t)) return log;
    const std::size_t rows = event_rows();
    const auto cut = [rows](auto v) {
        v.resize(rows);
        return v;
    };
    log.t = cut(doubles(ev::t));
    log.x = cut(doubles(ev::x));
    log.y = cut(doubles(ev::y));
    const std::int64_t n = has(rs::run::N) ? std::int64_t(particle_count()) : INT32_MAX;
    const auto kinds = cut(integers(ev::kind)), is = cut(integers(ev::i)),
               js = cut(integers(ev::j));
    for (std::size_t k = 0; k < rows; ++k) {
        if (kinds[k] < 0 || kinds[k] > ev::kRelaunch)
            damaged(ev::kind.path, fmt::format("holds the unknown code {} at row {}", kinds[k], k));
        if (is[k] < 0 || is[k] >= n)
            damaged(ev::i.path,
                    fmt::format("holds the id {} at row {}, outside [0, N = {})", is[k], k, n));
        if (js[k] < -1 || js[k] >= n)
            damaged(ev::j.path,
                    fmt::format("holds the id {} at row {}, outside [-1, N = {})", js[k], k, n));
        log.kind.push_back(std::uint8_t(kinds[k]));
        log.i.push_back(std::int32_t(is[k]));
        log.j.push_back(std::int32_t(js[k]));
    }
    return log;
}

}  // namespace bedload
