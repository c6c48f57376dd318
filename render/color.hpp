// Colour maps: viridis (perceptually uniform, for speed) and a colour-blind-safe palette (by id).
#pragma once
#include "render/image.hpp"

namespace bedload::render {

// Viridis at t in [0, 1] (clamped): linear interpolation between its values at tenths.
Rgba viridis(double t);
// The Okabe-Ito palette (grey in place of black, which is kept for ink), cycled by id.
Rgba id_color(int id);
// Relative luminance in [0, 1] of an sRGB colour, to pick dark or light ink on it.
double luminance(Rgba c);
Rgba with_alpha(Rgba c, double alpha);
Rgba mix(Rgba a, Rgba b, double t);

}  // namespace bedload::render
