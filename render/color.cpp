#include "render/color.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace bedload::render {

namespace {
// viridis(11): the map sampled at t = 0, 0.1, ..., 1.
constexpr std::array<std::array<int, 3>, 11> kViridis{{{0x44, 0x01, 0x54},
                                                       {0x48, 0x25, 0x76},
                                                       {0x41, 0x44, 0x87},
                                                       {0x35, 0x60, 0x8D},
                                                       {0x2A, 0x78, 0x8E},
                                                       {0x21, 0x90, 0x8C},
                                                       {0x22, 0xA8, 0x84},
                                                       {0x43, 0xBF, 0x71},
                                                       {0x7A, 0xD1, 0x51},
                                                       {0xBB, 0xDF, 0x27},
                                                       {0xFD, 0xE7, 0x25}}};
constexpr std::array<std::array<int, 3>, 8> kOkabeIto{{{0xE6, 0x9F, 0x00},
                                                       {0x56, 0xB4, 0xE9},
                                                       {0x00, 0x9E, 0x73},
                                                       {0xF0, 0xE4, 0x42},
                                                       {0x00, 0x72, 0xB2},
                                                       {0xD5, 0x5E, 0x00},
                                                       {0xCC, 0x79, 0xA7},
                                                       {0x99, 0x99, 0x99}}};
std::uint8_t lerp8(int a, int b, double t) {
    return std::uint8_t(std::clamp(int(std::lround(a + (b - a) * t)), 0, 255));
}
double linear(std::uint8_t c) {
    const double v = c / 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}
}  // namespace

Rgba viridis(double t) {
    if (!(t > 0)) t = 0;  // NaN maps to the bottom
    t = std::min(t, 1.0) * 10.0;
    const int k = std::min(int(t), 9);
    const double f = t - k;
    const auto& a = kViridis[std::size_t(k)];
    const auto& b = kViridis[std::size_t(k) + 1];
    return {lerp8(a[0], b[0], f), lerp8(a[1], b[1], f), lerp8(a[2], b[2], f), 255};
}

Rgba id_color(int id) {
    const auto& c = kOkabeIto[std::size_t(((id % 8) + 8) % 8)];
    return {std::uint8_t(c[0]), std::uint8_t(c[1]), std::uint8_t(c[2]), 255};
}

double luminance(Rgba c) {
    return 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
}

Rgba with_alpha(Rgba c, double alpha) {
    c.a = std::uint8_t(std::clamp(int(std::lround(alpha * 255.0)), 0, 255));
    return c;
}

Rgba mix(Rgba a, Rgba b, double t) {
    return {lerp8(a.r, b.r, t), lerp8(a.g, b.g, t), lerp8(a.b, b.b, t), lerp8(a.a, b.a, t)};
}

}  // namespace bedload::render
