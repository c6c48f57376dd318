// The display list: triangles in device pixels, solid or sampling the glyph atlas, drawn in
// order. The painter builds it from shapes and text given in output pixels.
#pragma once
#include <cstdint>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

#include "render/font.hpp"
#include "render/image.hpp"

namespace bedload::render {

struct Vertex {
    float x, y;  // device pixels, y down
    float s, t;  // atlas texel coordinates, normalised
    std::uint8_t r, g, b, a;
};

struct Rect {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    double width() const { return x1 - x0; }
    double height() const { return y1 - y0; }
    bool contains(double x, double y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

struct ClipBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // device pixels; x1 <= x0 means none
    bool operator==(const ClipBox&) const = default;
};

// Opaque solid shapes need neither blending nor the atlas; translucent ones blend; text
// samples the atlas and blends. Keeping them apart is most of the GL speed on llvmpipe.
enum class BatchKind : std::uint8_t { opaque, blend, text };

struct Batch {
    BatchKind kind = BatchKind::opaque;
    int page = 0;
    ClipBox clip;
    std::uint32_t first = 0, count = 0;  // into the index list
};

struct DisplayList {
    int width = 0, height = 0;  // device pixels
    Rgba background{255, 255, 255, 255};
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;
    std::vector<Batch> batches;
    void clear();
};

enum class Align { left, center, right };

class Painter {
  public:
    // `scale`: device pixels per output pixel (the supersampling factor).
    Painter(DisplayList& list, FontAtlas& fonts, int scale);

    int scale() const { return scale_; }
    FontAtlas& fonts() { return fonts_; }

    // Restricts what follows to `r` (output pixels, snapped outwards), or lifts the limit.
    void clip(const Rect& r);
    void unclip();

    void rect(const Rect& r, Rgba c);
    // A rectangle shaded linearly from `left` to `right`.
    void gradient(const Rect& r, Rgba left, Rgba right);
    void frame(const Rect& r, double width, Rgba c);  // outline inside r
    void disk(double cx, double cy, double radius, Rgba c);
    void ring(double cx, double cy, double r_in, double r_out, Rgba c);
    void line(double x0, double y0, double x1, double y1, double width, Rgba c);
    void triangle(double x0, double y0, double x1, double y1, double x2, double y2, Rgba c);
    // A shaft with a filled head whose tip is at (x1, y1).
    void arrow(double x0, double y0, double x1, double y1, double width, double head, Rgba c);

    // Text with its baseline at y; returns its width in output pixels.
    double text(double x, double y, std::string_view utf8, Face face, double size, Rgba c,
                Align align = Align::left);
    double text_width(std::string_view utf8, Face face, double size);
    // The ascender and descender (negative) of a face at `size`, in output pixels.
    double ascender(Face face, double size);
    double descender(Face face, double size);

    // Segments of a circle of device radius r that keep the chord error below ~0.1 px.
    static int segments(double device_radius);

  private:
    DisplayList& list_;
    FontAtlas& fonts_;
    int scale_;
    ClipBox clip_;
    Batch& batch(BatchKind kind, int page = 0);
    Batch& solid(Rgba c) { return batch(c.a == 255 ? BatchKind::opaque : BatchKind::blend); }
    std::uint32_t vertex(double x, double y, Rgba c);  // device coordinates
    int device_size(double size) const;
    std::map<int, std::vector<std::pair<double, double>>> circles_;  // unit circles by segments
    const std::vector<std::pair<double, double>>& circle(int n);
};

}  // namespace bedload::render
