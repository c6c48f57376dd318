#include "render/painter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bedload::render {

void DisplayList::clear() {
    vertices.clear();
    indices.clear();
    batches.clear();
}

Painter::Painter(DisplayList& list, FontAtlas& fonts, int scale)
    : list_(list), fonts_(fonts), scale_(scale) {}

void Painter::clip(const Rect& r) {
    clip_ = {int(std::floor(r.x0 * scale_)), int(std::floor(r.y0 * scale_)),
             int(std::ceil(r.x1 * scale_)), int(std::ceil(r.y1 * scale_))};
}
void Painter::unclip() {
    clip_ = {};
}

Batch& Painter::batch(BatchKind kind, int page) {
    if (list_.batches.empty() || list_.batches.back().kind != kind ||
        list_.batches.back().page != page || !(list_.batches.back().clip == clip_))
        list_.batches.push_back({kind, page, clip_, std::uint32_t(list_.indices.size()), 0});
    return list_.batches.back();
}

std::uint32_t Painter::vertex(double x, double y, Rgba c) {
    const float solid = FontAtlas::kSolidTexel / float(FontAtlas::kPageSize);
    list_.vertices.push_back({float(x), float(y), solid, solid, c.r, c.g, c.b, c.a});
    return std::uint32_t(list_.vertices.size() - 1);
}

int Painter::segments(double device_radius) {
    // Sagitta r (1 - cos(pi/n)) ~ r pi^2 / (2 n^2) <= 0.1 px.
    const double n = std::numbers::pi * std::sqrt(std::max(device_radius, 0.0) / 0.2);
    return std::clamp(int(std::ceil(n)), 8, 256);
}

void Painter::rect(const Rect& r, Rgba c) {
    gradient(r, c, c);
}

void Painter::gradient(const Rect& r, Rgba left, Rgba right) {
    Batch& b = batch(left.a == 255 && right.a == 255 ? BatchKind::opaque : BatchKind::blend);
    const double k = scale_;
    const auto v0 = vertex(r.x0 * k, r.y0 * k, left), v1 = vertex(r.x1 * k, r.y0 * k, right);
    const auto v2 = vertex(r.x1 * k, r.y1 * k, right), v3 = vertex(r.x0 * k, r.y1 * k, left);
    list_.indices.insert(list_.indices.end(), {v0, v1, v2, v0, v2, v3});
    b.count += 6;
}

void Painter::frame(const Rect& r, double w, Rgba c) {
    rect({r.x0, r.y0, r.x1, r.y0 + w}, c);
    rect({r.x0, r.y1 - w, r.x1, r.y1}, c);
    rect({r.x0, r.y0 + w, r.x0 + w, r.y1 - w}, c);
    rect({r.x1 - w, r.y0 + w, r.x1, r.y1 - w}, c);
}

const std::vector<std::pair<double, double>>& Painter::circle(int n) {
    auto& unit = circles_[n];
    if (unit.empty())
        for (int i = 0; i < n; ++i) {
            const double a = 2 * std::numbers::pi * i / n;
            unit.emplace_back(std::cos(a), std::sin(a));
        }
    return unit;
}

void Painter::disk(double cx, double cy, double radius, Rgba c) {
    Batch& b = solid(c);
    const double k = scale_, r = radius * k;
    if (r < 1.0) {
        // Below a pixel only the covered area shows: a square of the disk's area, 2 triangles.
        const double h = 0.5 * std::sqrt(std::numbers::pi) * r;
        const auto v0 = vertex(cx * k - h, cy * k - h, c), v1 = vertex(cx * k + h, cy * k - h, c);
        const auto v2 = vertex(cx * k + h, cy * k + h, c), v3 = vertex(cx * k - h, cy * k + h, c);
        list_.indices.insert(list_.indices.end(), {v0, v1, v2, v0, v2, v3});
        b.count += 6;
        return;
    }
    const int n = segments(r);
    const auto centre = vertex(cx * k, cy * k, c);
    for (const auto& [ca, sa] : circle(n)) vertex(cx * k + r * ca, cy * k + r * sa, c);
    for (int i = 0; i < n; ++i)
        list_.indices.insert(list_.indices.end(), {centre, centre + 1 + std::uint32_t(i),
                                                   centre + 1 + std::uint32_t((i + 1) % n)});
    b.count += std::uint32_t(3 * n);
}

void Painter::ring(double cx, double cy, double r_in, double r_out, Rgba c) {
    Batch& b = solid(c);
    const double k = scale_;
    const int n = segments(r_out * k);
    const auto first = std::uint32_t(list_.vertices.size());
    for (const auto& [ca, sa] : circle(n)) {
        vertex((cx + r_in * ca) * k, (cy + r_in * sa) * k, c);
        vertex((cx + r_out * ca) * k, (cy + r_out * sa) * k, c);
    }
    for (int i = 0; i < n; ++i) {
        const std::uint32_t a0 = first + 2 * std::uint32_t(i),
                            a1 = first + 2 * std::uint32_t((i + 1) % n);
        list_.indices.insert(list_.indices.end(), {a0, a0 + 1, a1 + 1, a0, a1 + 1, a1});
    }
    b.count += std::uint32_t(6 * n);
}

void Painter::line(double x0, double y0, double x1, double y1, double width, Rgba c) {
    const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
    if (len <= 0) return;
    const double nx = -dy / len * width / 2, ny = dx / len * width / 2;
    Batch& b = solid(c);
    const double k = scale_;
    const auto v0 = vertex((x0 + nx) * k, (y0 + ny) * k, c),
               v1 = vertex((x1 + nx) * k, (y1 + ny) * k, c);
    const auto v2 = vertex((x1 - nx) * k, (y1 - ny) * k, c),
               v3 = vertex((x0 - nx) * k, (y0 - ny) * k, c);
    list_.indices.insert(list_.indices.end(), {v0, v1, v2, v0, v2, v3});
    b.count += 6;
}

void Painter::triangle(double x0, double y0, double x1, double y1, double x2, double y2, Rgba c) {
    Batch& b = solid(c);
    const double k = scale_;
    const auto v0 = vertex(x0 * k, y0 * k, c), v1 = vertex(x1 * k, y1 * k, c),
               v2 = vertex(x2 * k, y2 * k, c);
    list_.indices.insert(list_.indices.end(), {v0, v1, v2});
    b.count += 3;
}

void Painter::arrow(double x0, double y0, double x1, double y1, double width, double head, Rgba c) {
    const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
    if (len <= 0) return;
    const double ux = dx / len, uy = dy / len;
    head = std::min(head, len);
    const double bx = x1 - ux * head, by = y1 - uy * head;  // base of the head
    line(x0, y0, bx + ux * 0.5 * width, by + uy * 0.5 * width, width, c);
    const double hw = head * 0.45;
    triangle(x1, y1, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw, c);
}

int Painter::device_size(double size) const {
    return std::max(1, int(std::lround(size * scale_)));
}

double Painter::text_width(std::string_view utf8, Face face, double size) {
    return fonts_.width(face, device_size(size), utf8) / double(scale_);
}
double Painter::ascender(Face face, double size) {
    return fonts_.metrics(face, device_size(size)).ascender / double(scale_);
}
double Painter::descender(Face face, double size) {
    return fonts_.metrics(face, device_size(size)).descender / double(scale_);
}

double Painter::text(double x, double y, std::string_view utf8, Face face, double size, Rgba c,
                     Align align) {
    const int px = device_size(size);
    const int width = fonts_.width(face, px, utf8);
    // Glyph quads on whole device pixels, so that atlas texels map one to one.
    int pen = int(std::lround(x * scale_));
    if (align == Align::center) pen -= width / 2;
    if (align == Align::right) pen -= width;
    const int base = int(std::lround(y * scale_));
    const float inv = 1.0f / float(FontAtlas::kPageSize);
    char32_t prev = 0;
    for (char32_t ch : utf8_decode(utf8)) {
        if (prev) pen += fonts_.kerning(face, px, prev, ch);
        const FontAtlas::Glyph g = fonts_.glyph(face, px, ch);
        if (g.w > 0 && g.h > 0) {
            Batch& b = batch(BatchKind::text, g.page);
            const float gx = float(pen + g.left), gy = float(base - g.top);
            const float s0 = float(g.x) * inv, t0 = float(g.y) * inv;
            const float s1 = float(g.x + g.w) * inv, t1 = float(g.y + g.h) * inv;
            const auto first = std::uint32_t(list_.vertices.size());
            list_.vertices.push_back({gx, gy, s0, t0, c.r, c.g, c.b, c.a});
            list_.vertices.push_back({gx + float(g.w), gy, s1, t0, c.r, c.g, c.b, c.a});
            list_.vertices.push_back(
                {gx + float(g.w), gy + float(g.h), s1, t1, c.r, c.g, c.b, c.a});
            list_.vertices.push_back({gx, gy + float(g.h), s0, t1, c.r, c.g, c.b, c.a});
            list_.indices.insert(list_.indices.end(),
                                 {first, first + 1, first + 2, first, first + 2, first + 3});
            b.count += 6;
        }
        pen += g.advance;
        prev = ch;
    }
    return width / double(scale_);
}

}  // namespace bedload::render
