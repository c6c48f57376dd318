// Text: DejaVu glyphs rasterised by FreeType into atlas pages that the canvas samples.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace bedload::render {

enum class Face { regular, bold };

// The font directory of the Debian package fonts-dejavu-core.
inline constexpr const char* kFontDir = "/usr/share/fonts/truetype/dejavu";

class FontAtlas {
  public:
    static constexpr int kPageSize = 2048;

    struct Glyph {
        int page = 0;
        int x = 0, y = 0, w = 0, h = 0;  // texels on the page
        int left = 0, top = 0;           // bitmap offset from the pen (top: above the baseline)
        int advance = 0;                 // pixels
    };
    struct Page {
        std::vector<std::uint8_t> alpha;  // kPageSize^2 coverage values
        int version = 0;                  // bumped whenever a glyph is added
        int shelf_x = 0, shelf_y = 0, shelf_h = 0;
        int used_rows = 0;  // rows [0, used_rows) hold glyphs
    };
    struct Metrics {
        int ascender = 0, descender = 0;  // pixels; descender is negative
    };

    FontAtlas();  // throws InputError naming fonts-dejavu-core when the fonts are missing
    ~FontAtlas();
    FontAtlas(const FontAtlas&) = delete;
    FontAtlas& operator=(const FontAtlas&) = delete;

    const Glyph& glyph(Face face, int px, char32_t c);
    int kerning(Face face, int px, char32_t left, char32_t right);
    Metrics metrics(Face face, int px);
    int width(Face face, int px, std::string_view utf8);

    const std::vector<Page>& pages() const { return pages_; }
    // Texel coordinates of an always-opaque texel: solid geometry samples it.
    static constexpr float kSolidTexel = 0.5f;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::vector<Page> pages_;
    std::map<std::tuple<int, int, char32_t>, Glyph> glyphs_;
    std::map<std::tuple<int, int, char32_t, char32_t>, int> kerning_;
    void select(Face face, int px);
    Page& new_page();
};

// Decodes UTF-8 (invalid bytes become U+FFFD).
std::vector<char32_t> utf8_decode(std::string_view s);

}  // namespace bedload::render
