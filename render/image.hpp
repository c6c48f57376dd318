// RGB images, PNG output and the write-to-temp-then-rename rule for every output file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace bedload::render {

struct Rgba {
    std::uint8_t r = 0, g = 0, b = 0, a = 255;
    bool operator==(const Rgba&) const = default;
};

struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes a pixel

    Image() = default;
    Image(int w, int h, Rgba fill = {255, 255, 255, 255});
    std::uint8_t* row(int y) { return rgb.data() + std::size_t(y) * std::size_t(width) * 3; }
    const std::uint8_t* row(int y) const {
        return rgb.data() + std::size_t(y) * std::size_t(width) * 3;
    }
    Rgba at(int x, int y) const;
};

// An output written under `path + ".part"` and renamed to `path` on commit(), so that
// a failure never leaves a partial file under the target name.
class PendingFile {
  public:
    explicit PendingFile(std::string path);
    ~PendingFile();  // removes the part file unless committed
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    const std::string& part() const { return part_; }
    const std::string& path() const { return path_; }
    void commit();

  private:
    std::string path_, part_;
    bool committed_ = false;
};

// Throws InputError naming `path` unless its directory exists and is writable.
void check_writable(const std::string& path);

struct PngInfo {
    int dpi = 0;  // pHYs resolution; 0 writes none
    std::string software = "bedload render";
};

// Writes `image` to `path` via a part file. Deterministic: no timestamps, fixed settings.
void write_png(const Image& image, const std::string& path, const PngInfo& info = {});
Image read_png(const std::string& path);

}  // namespace bedload::render
