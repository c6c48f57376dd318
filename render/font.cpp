#include "render/font.hpp"

#include <fmt/format.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <filesystem>

#include "core/scene.hpp"

namespace bedload::render {

struct FontAtlas::Impl {
    FT_Library library = nullptr;
    FT_Face faces[2] = {nullptr, nullptr};
    int selected_face = -1, selected_px = -1;
};

namespace {
const char* kFaceFiles[2] = {"DejaVuSans.ttf", "DejaVuSans-Bold.ttf"};
constexpr int kPad = 1;  // empty texels around each glyph, so nearest sampling never bleeds
}  // namespace

FontAtlas::FontAtlas() : impl_(std::make_unique<Impl>()) {
    if (FT_Init_FreeType(&impl_->library) != 0)
        throw std::runtime_error("FreeType: cannot initialise");
    for (int k = 0; k < 2; ++k) {
        const std::string path = std::string(kFontDir) + "/" + kFaceFiles[k];
        if (!std::filesystem::exists(path) ||
            FT_New_Face(impl_->library, path.c_str(), 0, &impl_->faces[k]) != 0)
            throw InputError(fmt::format(
                "font {} not found; install the Debian package 'fonts-dejavu-core'", path));
    }
    new_page();
}

FontAtlas::~FontAtlas() {
    for (FT_Face f : impl_->faces)
        if (f) FT_Done_Face(f);
    if (impl_->library) FT_Done_FreeType(impl_->library);
}

FontAtlas::Page& FontAtlas::new_page() {
    Page p;
    p.alpha.assign(std::size_t(kPageSize) * kPageSize, 0);
    // The solid texel block at the origin (2x2, so nearest sampling at 0.5 stays inside).
    p.alpha[0] = p.alpha[1] = p.alpha[kPageSize] = p.alpha[kPageSize + 1] = 255;
    p.shelf_x = 2 + kPad;
    p.shelf_y = 0;
    p.shelf_h = 2;
    p.used_rows = 2;
    pages_.push_back(std::move(p));
    return pages_.back();
}

void FontAtlas::select(Face face, int px) {
    const int f = int(face);
    if (impl_->selected_face == f && impl_->selected_px == px) return;
    if (FT_Set_Pixel_Sizes(impl_->faces[f], 0, FT_UInt(px)) != 0)
        throw std::runtime_error(fmt::format("FreeType: cannot set size {} px", px));
    impl_->selected_face = f;
    impl_->selected_px = px;
}

const FontAtlas::Glyph& FontAtlas::glyph(Face face, int px, char32_t c) {
    px = std::max(px, 1);
    const auto key = std::make_tuple(int(face), px, c);
    if (auto it = glyphs_.find(key); it != glyphs_.end()) return it->second;
    select(face, px);
    FT_Face ft = impl_->faces[int(face)];
    FT_UInt index = FT_Get_Char_Index(ft, FT_ULong(c));
    if (index == 0) index = FT_Get_Char_Index(ft, FT_ULong(U'?'));
    // Light hinting: vertical-only grid fitting keeps the DejaVu shapes and crisp baselines.
    if (FT_Load_Glyph(ft, index, FT_LOAD_TARGET_LIGHT) != 0 ||
        FT_Render_Glyph(ft->glyph, FT_RENDER_MODE_NORMAL) != 0)
        throw std::runtime_error(fmt::format("FreeType: cannot render U+{:04X}", std::uint32_t(c)));
    const FT_Bitmap& bm = ft->glyph->bitmap;
    Glyph g;
    g.w = int(bm.width);
    g.h = int(bm.rows);
    g.left = ft->glyph->bitmap_left;
    g.top = ft->glyph->bitmap_top;
    g.advance = int((ft->glyph->advance.x + 32) >> 6);
    if (g.w + 2 * kPad > kPageSize || g.h + 2 * kPad > kPageSize)
        throw InputError(fmt::format("text size {} px is too large", px));
    Page* page = &pages_.back();
    if (page->shelf_x + g.w + kPad > kPageSize) {  // next shelf
        page->shelf_y += page->shelf_h + kPad;
        page->shelf_x = kPad;
        page->shelf_h = 0;
    }
    if (page->shelf_y + g.h + kPad > kPageSize) page = &new_page();
    if (page->shelf_x + g.w + kPad > kPageSize) {
        page->shelf_y += page->shelf_h + kPad;
        page->shelf_x = kPad;
        page->shelf_h = 0;
    }
    g.page = int(pages_.size()) - 1;
    g.x = page->shelf_x;
    g.y = page->shelf_y;
    for (int r = 0; r < g.h; ++r)
        std::copy_n(bm.buffer + std::ptrdiff_t(r) * bm.pitch, g.w,
                    page->alpha.begin() + std::ptrdiff_t(g.y + r) * kPageSize + g.x);
    page->shelf_x += g.w + kPad;
    page->shelf_h = std::max(page->shelf_h, g.h);
    page->used_rows = std::max(page->used_rows, g.y + g.h);
    ++page->version;
    return glyphs_.emplace(key, g).first->second;
}

int FontAtlas::kerning(Face face, int px, char32_t left, char32_t right) {
    const auto key = std::make_tuple(int(face), px, left, right);
    if (auto it = kerning_.find(key); it != kerning_.end()) return it->second;
    FT_Face ft = impl_->faces[int(face)];
    int k = 0;
    if (FT_HAS_KERNING(ft)) {
        select(face, px);
        FT_Vector v{};
        FT_Get_Kerning(ft, FT_Get_Char_Index(ft, FT_ULong(left)),
                       FT_Get_Char_Index(ft, FT_ULong(right)), FT_KERNING_DEFAULT, &v);
        k = int((v.x + 32) >> 6);
    }
    kerning_.emplace(key, k);
    return k;
}

FontAtlas::Metrics FontAtlas::metrics(Face face, int px) {
    select(face, std::max(px, 1));
    const FT_Size_Metrics& m = impl_->faces[int(face)]->size->metrics;
    return {int((m.ascender + 32) >> 6), int((m.descender - 32) / 64)};
}

int FontAtlas::width(Face face, int px, std::string_view utf8) {
    int w = 0;
    char32_t prev = 0;
    for (char32_t c : utf8_decode(utf8)) {
        if (prev) w += kerning(face, px, prev, c);
        w += glyph(face, px, c).advance;
        prev = c;
    }
    return w;
}

std::vector<char32_t> utf8_decode(std::string_view s) {
    std::vector<char32_t> out;
    for (std::size_t i = 0; i < s.size();) {
        const auto b = static_cast<unsigned char>(s[i]);
        int n = b < 0x80 ? 0 : (b >> 5) == 6 ? 1 : (b >> 4) == 14 ? 2 : (b >> 3) == 30 ? 3 : -1;
        if (n < 0 || i + std::size_t(n) >= s.size()) {
            out.push_back(0xFFFD);
            ++i;
            continue;
        }
        char32_t c = n == 0 ? b : char32_t(b & (0x3F >> n));
        bool ok = true;
        for (int k = 1; k <= n; ++k) {
            const auto cb = static_cast<unsigned char>(s[i + std::size_t(k)]);
            if ((cb >> 6) != 2) ok = false;
            c = (c << 6) | (cb & 0x3F);
        }
        out.push_back(ok ? c : 0xFFFD);
        i += ok ? std::size_t(n) + 1 : 1;
    }
    return out;
}

}  // namespace bedload::render
