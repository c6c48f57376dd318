#include "render/image.hpp"

#include <fmt/format.h>
#include <png.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/scene.hpp"

namespace bedload::render {

Image::Image(int w, int h, Rgba fill)
    : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3) {
    for (std::size_t k = 0; k < rgb.size(); k += 3) {
        rgb[k] = fill.r;
        rgb[k + 1] = fill.g;
        rgb[k + 2] = fill.b;
    }
}

Rgba Image::at(int x, int y) const {
    const std::uint8_t* p = row(y) + std::size_t(x) * 3;
    return {p[0], p[1], p[2], 255};
}

PendingFile::PendingFile(std::string path) : path_(std::move(path)), part_(path_ + ".part") {}

PendingFile::~PendingFile() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove(part_, ec);
}

void PendingFile::commit() {
    std::error_code ec;
    std::filesystem::rename(part_, path_, ec);
    if (ec)
        throw InputError(fmt::format("{}: cannot rename from {}: {}", path_, part_, ec.message()));
    committed_ = true;
}

void check_writable(const std::string& path) {
    namespace fs = std::filesystem;
    if (path.empty()) throw InputError("an output path is empty");
    const fs::path p(path);
    if (fs::is_directory(p))
        throw InputError(fmt::format("{}: is a directory, not a file name", path));
    fs::path dir = p.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir))
        throw InputError(fmt::format("{}: directory {} does not exist", path, dir.string()));
    if (access(dir.c_str(), W_OK) != 0)
        throw InputError(fmt::format("{}: directory {} is not writable", path, dir.string()));
}

namespace {
struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

// libpng reports errors by longjmp, so this function holds only trivially destructible
// locals (the libpng-documented pattern); it returns false on failure.
bool encode_png(std::FILE* f, const Image& image, int dpi, const char* software) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_init_io(png, f);
    // Fixed settings, so that the bytes depend on the pixels only.
    png_set_compression_level(png, 6);
    png_set_filter(png, 0, PNG_FILTER_SUB | PNG_FILTER_UP | PNG_FILTER_PAETH);
    png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    if (dpi > 0) {
        const auto per_metre = png_uint_32(dpi / 0.0254 + 0.5);
        png_set_pHYs(png, info, per_metre, per_metre, PNG_RESOLUTION_METER);
    }
    png_text text{};
    text.compression = PNG_TEXT_COMPRESSION_NONE;
    text.key = const_cast<png_charp>("Software");
    text.text = const_cast<png_charp>(software);
    png_set_text(png, info, &text, 1);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y) png_write_row(png, const_cast<png_bytep>(image.row(y)));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return true;
}
}  // namespace

void write_png(const Image& image, const std::string& path, const PngInfo& info) {
    check_writable(path);
    PendingFile out(path);
    {
        std::unique_ptr<std::FILE, FileCloser> f(std::fopen(out.part().c_str(), "wb"));
        if (!f) throw InputError(fmt::format("{}: cannot open for writing", out.part()));
        if (!encode_png(f.get(), image, info.dpi, info.software.c_str()) ||
            std::fflush(f.get()) != 0 || std::ferror(f.get()))
            throw std::runtime_error(fmt::format("{}: PNG write failed (disk full?)", path));
    }
    out.commit();
}

Image read_png(const std::string& path) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path.c_str()))
        throw InputError(fmt::format("{}: not a readable PNG ({})", path, img.message));
    img.format = PNG_FORMAT_RGB;
    Image out(int(img.width), int(img.height));
    if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr)) {
        png_image_free(&img);
        throw InputError(fmt::format("{}: PNG decode failed ({})", path, img.message));
    }
    return out;
}

}  // namespace bedload::render
