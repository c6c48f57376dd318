#include "tests/fuzz/run_file_edits.hpp"

#include <hdf5.h>

#include <algorithm>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "tests/fuzz/file_image.hpp"

namespace bedload::fuzz {

namespace {

herr_t add_attribute(hid_t, const char* name, const H5A_info_t*, void* into) {
    auto* out = static_cast<std::pair<Objects*, std::string>*>(into);
    out->first->attributes.emplace_back(out->second, name);
    return 0;
}

herr_t add_object(hid_t, const char* name, const H5O_info_t* info, void* into) {
    auto* objects = static_cast<Objects*>(into);
    std::string path = "/";
    if (std::string_view(name) != ".") path += name;
    if (info->type == H5O_TYPE_GROUP) objects->groups.push_back(path);
    if (info->type == H5O_TYPE_DATASET) objects->datasets.push_back(path);
    return 0;
}

Objects objects_of(hid_t file) {
    Objects o;
    H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, add_object, &o);
    std::vector<std::string> all = o.groups;
    all.insert(all.end(), o.datasets.begin(), o.datasets.end());
    for (const auto& path : all) {
        std::pair<Objects*, std::string> into{&o, path};
        H5Aiterate_by_name(file, path.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr, add_attribute,
                           &into, H5P_DEFAULT);
    }
    return o;
}

const std::string& object_of(const std::string& path) {
    return path;
}

const std::string& object_of(const std::pair<std::string, std::string>& attribute) {
    return attribute.first;
}

// One of `from`, as the program says; its object is noted as edited.
template <class T>
const T* choose(const std::vector<T>& from, Program& p, std::set<std::string>& edited) {
    if (from.empty()) return nullptr;
    const T& chosen = from[(std::size_t(p.byte()) << 8 | p.byte()) % from.size()];
    edited.insert(object_of(chosen));
    return &chosen;
}

// A type for a replacement object (the caller closes it).
hid_t any_type(Program& p) {
    switch (p.pick(11)) {
        case 0:
            return H5Tcopy(H5T_NATIVE_DOUBLE);
        case 1:
            return H5Tcopy(H5T_NATIVE_FLOAT);
        case 2:
            return H5Tcopy(H5T_NATIVE_INT64);
        case 3:
            return H5Tcopy(H5T_NATIVE_INT32);
        case 4:
            return H5Tcopy(H5T_NATIVE_UINT8);
        case 5:
            return H5Tcopy(H5T_NATIVE_INT8);
        case 6:
            return H5Tcopy(H5T_NATIVE_UINT64);
        case 7: {
            hid_t t = H5Tcopy(H5T_C_S1);
            H5Tset_size(t, H5T_VARIABLE);
            return t;
        }
        case 8: {
            hid_t t = H5Tcopy(H5T_C_S1);
            H5Tset_size(t, 1 + p.pick(8));
            return t;
        }
        case 9: {
            hid_t t = H5Tcreate(H5T_COMPOUND, 12);
            H5Tinsert(t, "a", 0, H5T_NATIVE_DOUBLE);
            H5Tinsert(t, "b", 8, H5T_NATIVE_INT32);
            return t;
        }
        default: {
            const hsize_t two = 2;
            return H5Tarray_create2(H5T_NATIVE_DOUBLE, 1, &two);
        }
    }
}

// A dataspace of rank 0 to 3 (or null), at most 2^10 points (the caller closes it).
hid_t any_space(Program& p) {
    static constexpr hsize_t kSizes[] = {0, 1, 2, 3, 5, 16, 100, 1000};
    const std::size_t rank = p.pick(5);
    if (rank == 0) return H5Screate(H5S_SCALAR);
    if (rank == 4) return H5Screate(H5S_NULL);
    hsize_t dims[3];
    hsize_t points = 1;
    for (std::size_t k = 0; k < rank; ++k) {
        dims[k] = kSizes[p.pick(8)];
        if (points * std::max<hsize_t>(dims[k], 1) > (1u << 10)) dims[k] = 1;
        points *= std::max<hsize_t>(dims[k], 1);
    }
    return H5Screate_simple(int(rank), dims, nullptr);
}

// Values for every point of `space` in `type`: raw bytes of the program, or text.
void fill(hid_t type, hid_t space, Program& p, std::vector<char>& bytes,
          std::vector<std::string>& texts, std::vector<const char*>& pointers) {
    const hssize_t points = H5Sget_select_npoints(space);
    const std::size_t n = points > 0 ? std::size_t(points) : 0;
    if (H5Tis_variable_str(type) > 0) {
        texts.assign(n, "");
        pointers.assign(n, nullptr);
        const std::string t = p.text(n == 1 ? 4096 : 16);
        for (std::size_t k = 0; k < n; ++k) texts[k] = t, pointers[k] = texts[k].c_str();
        return;
    }
    bytes.assign(n * H5Tget_size(type), 0);
    for (char& b : bytes) b = char(p.byte());
}

void replace_dataset(hid_t file, const std::string& path, Program& p) {
    H5Ldelete(file, path.c_str(), H5P_DEFAULT);
    const hid_t type = any_type(p), space = any_space(p);
    const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    const hid_t ds = H5Dcreate2(file, path.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<char> bytes;
    std::vector<std::string> texts;
    std::vector<const char*> pointers;
    fill(type, space, p, bytes, texts, pointers);
    const void* data = H5Tis_variable_str(type) > 0 ? static_cast<const void*>(pointers.data())
                                                    : static_cast<const void*>(bytes.data());
    if (ds >= 0 && H5Sget_select_npoints(space) > 0)
        H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    if (ds >= 0) H5Dclose(ds);
    H5Pclose(lcpl), H5Sclose(space), H5Tclose(type);
}

// libhdf5 1.10.8 writes through a null pointer (H5Awrite, in H5O__attr_write_cb) when an
// attribute is written after an attribute of the same name on another object was made in a
// null dataspace (tests/fuzz/hdf5_defects/): no attribute is written in the program after
// that. The reader still meets the null-space attribute, and attributes written before it.
bool null_space_attribute_made = false;
// It also overflows a heap buffer (H5Awrite, in H5O__attr_write) when an attribute deleted
// and made anew with a larger type is written again through a conversion
// (tests/fuzz/hdf5_defects/): once an attribute is made anew, change_attribute_value
// writes none. The new attribute's own values are written as it is made.
bool attribute_made_anew = false;

void replace_attribute(hid_t file, const std::string& object, const std::string& name, Program& p) {
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
    const hid_t type = any_type(p), space = any_space(p);
    if (H5Sget_simple_extent_type(space) == H5S_NULL) null_space_attribute_made = true;
    attribute_made_anew = true;
    const hid_t a = H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT);
    std::vector<char> bytes;
    std::vector<std::string> texts;
    std::vector<const char*> pointers;
    fill(type, space, p, bytes, texts, pointers);
    const void* data = H5Tis_variable_str(type) > 0 ? static_cast<const void*>(pointers.data())
                                                    : static_cast<const void*>(bytes.data());
    if (a >= 0 && !null_space_attribute_made && H5Sget_select_npoints(space) > 0)
        H5Awrite(a, type, data);
    if (a >= 0) H5Aclose(a);
    H5Sclose(space), H5Tclose(type);
}

// Text where the type is a string (the stored scene among them), else one point a number.
void change_dataset_value(hid_t file, const std::string& path, Program& p) {
    const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (ds < 0) return;
    const hid_t type = H5Dget_type(ds), space = H5Dget_space(ds);
    const hssize_t points = H5Sget_simple_extent_npoints(space);
    if (H5Tis_variable_str(type) > 0 && points == 1) {
        const std::string t = p.text(8192);
        const char* c = t.c_str();
        H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &c);
    } else if (points > 0 && H5Sget_simple_extent_ndims(space) > 0) {
        const hsize_t at = p.u32() % hsize_t(points);
        std::vector<hsize_t> coords(std::size_t(H5Sget_simple_extent_ndims(space)));
        std::vector<hsize_t> dims(coords.size());
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        hsize_t rest = at;
        for (std::size_t k = coords.size(); k-- > 0;) coords[k] = rest % dims[k], rest /= dims[k];
        H5Sselect_elements(space, H5S_SELECT_SET, 1, coords.data());
        const hsize_t one = 1;
        const hid_t mem = H5Screate_simple(1, &one, nullptr);
        const double v = p.number();
        H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem, space, H5P_DEFAULT, &v);
        H5Sclose(mem);
    }
    H5Sclose(space), H5Tclose(type), H5Dclose(ds);
}

void change_attribute_value(hid_t file, const std::string& object, const std::string& name,
                            Program& p) {
    if (null_space_attribute_made || attribute_made_anew) return;
    const hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return;
    const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
    const hssize_t points = H5Sget_simple_extent_npoints(space);
    if (H5Tis_variable_str(type) > 0 && points == 1) {
        const std::string t = p.text(256);
        const char* c = t.c_str();
        H5Awrite(a, type, &c);
    } else if (points > 0 && H5Tget_class(type) != H5T_STRING) {
        std::vector<double> values(std::size_t(points), p.number());
        H5Awrite(a, H5T_NATIVE_DOUBLE, values.data());
    }
    H5Sclose(space), H5Tclose(type), H5Aclose(a);
}

// A chunked dataset grown or shrunk along each dimension its maximum allows (to at most
// about 2^16 points: a reader's memory for a huge extent is a question of its own).
void resize(hid_t file, const std::string& path, Program& p) {
    const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (ds < 0) return;
    const hid_t space = H5Dget_space(ds);
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank > 0 && rank <= 3) {
        hsize_t dims[3], most[3];
        H5Sget_simple_extent_dims(space, dims, most);
        for (int k = 0; k < rank; ++k) {
            const hsize_t d = dims[k];
            const hsize_t choices[] = {0, 1, d > 0 ? d - 1 : 0, d + 1, 2 * d + 1, d / 2};
            dims[k] = std::min(choices[p.pick(6)], most[k]);
            if (dims[k] > 4096) dims[k] = 4096;
        }
        hsize_t points = 1;
        for (int k = 0; k < rank; ++k) points *= std::max<hsize_t>(dims[k], 1);
        if (points > (1u << 16)) dims[0] = std::min<hsize_t>(dims[0], 1);
        H5Dset_extent(ds, dims);
    }
    H5Sclose(space), H5Dclose(ds);
}

void swap_kind(hid_t file, const Objects& o, Program& p, std::set<std::string>& edited) {
    if (p.byte() & 1) {
        if (const auto* path = choose(o.datasets, p, edited)) {
            H5Ldelete(file, path->c_str(), H5P_DEFAULT);
            const hid_t g = H5Gcreate2(file, path->c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            if (g >= 0) H5Gclose(g);
        }
    } else if (const auto* path = choose(o.groups, p, edited); path && *path != "/") {
        replace_dataset(file, *path, p);
    }
}

void edit(hid_t file, const Objects& o, Program& p, std::set<std::string>& edited) {
    switch (p.pick(9)) {
        case 0:
            if (const auto* d = choose(o.datasets, p, edited))
                H5Ldelete(file, d->c_str(), H5P_DEFAULT);
            break;
        case 1:
            if (const auto* g = choose(o.groups, p, edited); g && *g != "/")
                H5Ldelete(file, g->c_str(), H5P_DEFAULT);
            break;
        case 2:
            if (const auto* a = choose(o.attributes, p, edited))
                H5Adelete_by_name(file, a->first.c_str(), a->second.c_str(), H5P_DEFAULT);
            break;
        case 3:
            if (const auto* d = choose(o.datasets, p, edited)) replace_dataset(file, *d, p);
            break;
        case 4:
            if (const auto* a = choose(o.attributes, p, edited))
                replace_attribute(file, a->first, a->second, p);
            break;
        case 5:
            if (const auto* d = choose(o.datasets, p, edited)) change_dataset_value(file, *d, p);
            break;
        case 6:
            if (const auto* a = choose(o.attributes, p, edited))
                change_attribute_value(file, a->first, a->second, p);
            break;
        case 7:
            if (const auto* d = choose(o.datasets, p, edited)) resize(file, *d, p);
            break;
        default:
            swap_kind(file, o, p, edited);
    }
}

// The image opened read-write in `memory` (HDF5's core driver, nothing written to disk).
hid_t open_image(const std::vector<char>& image, ImageMemory& memory) {
    const hid_t fapl = memory.access_list(image, true);
    const hid_t file = H5Fopen("edited.h5", H5F_ACC_RDWR, fapl);
    H5Pclose(fapl);
    return file;
}

}  // namespace

SeedFile seed_file(std::vector<char> image) {
    SeedFile seed{std::move(image), {}};
    ImageMemory memory;
    const hid_t file = open_image(seed.image, memory);
    if (file < 0) return seed;
    seed.objects = objects_of(file);
    H5Fclose(file);
    return seed;
}

void edit_image(const SeedFile& seed, Program& program, std::vector<char>& image,
                std::set<std::string>& edited, int most_edits) {
    edited.clear();
    null_space_attribute_made = false;
    attribute_made_anew = false;
    static ImageMemory memory;
    const hid_t file = open_image(seed.image, memory);
    if (file < 0) {
        image = seed.image;
        return;
    }
    for (int k = 0; k < most_edits && !program.done(); ++k)
        edit(file, seed.objects, program, edited);
    H5Fclose(file);
    memory.written_image(image);
}

}  // namespace bedload::fuzz
