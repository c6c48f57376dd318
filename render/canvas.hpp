// The off-screen GL canvas: an OSMesa (llvmpipe) core-profile context drawing display lists
// into a multisampled framebuffer, resolved by a blit and read back tile by tile.
#pragma once
#include <memory>

#include "render/font.hpp"
#include "render/image.hpp"
#include "render/painter.hpp"

namespace bedload::render {

class Canvas {
  public:
    Canvas();  // throws with a one-line reason when no context can be made
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    // Draws `list` (list.width x list.height device pixels), multisampled when `multisample`
    // (resolved by a blit), and box-filters it by `supersample` into `out` at (ox, oy); the
    // device size must be a multiple of `supersample`.
    void draw(const DisplayList& list, const FontAtlas& fonts, bool multisample, int supersample,
              Image& out, int ox = 0, int oy = 0);

    int samples() const;   // MSAA samples per pixel
    int max_tile() const;  // largest tile side in device pixels

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace bedload::render
