// The render stage: snapshot strips, single frames and movies from a run file. Options
// default to the scene's `render:` section stored in the run, overridden key by key.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/canvas.hpp"
#include "render/figure.hpp"
#include "render/font.hpp"
#include "render/image.hpp"
#include "render/run_data.hpp"

namespace bedload::render {

// Publication mode: three times the pixels, 2x2 supersampling on top of the multisampling,
// and 600 dpi in the PNG (a 1280 px figure becomes 3840 px, 16 cm wide).
inline constexpr int kPublicationScale = 3;
inline constexpr int kPublicationSupersample = 2;
inline constexpr int kPublicationDpi = 600;
// The default movie: the last seconds of the run.
inline constexpr double kDefaultMovieSpan = 1.0;

struct RenderOptions {
    std::vector<std::string> overrides;  // "render.key=value", applied to the stored scene
    std::optional<std::pair<double, double>> view;  // x range shown [m]
    bool publication = false;
};

class Renderer {
  public:
    Renderer(const std::string& run_path, const RenderOptions& options = {});
    ~Renderer();

    RunData& data() { return data_; }
    const Scene::Render& options() const { return opt_; }
    const Settings& settings() const { return settings_; }

    // The strip's requested frame times; throws InputError when outside the run.
    std::vector<double> strip_times() const;
    // The movie's time window and frames; throws InputError when outside the run.
    std::pair<double, double> movie_window() const;
    std::size_t movie_frames() const;
    double movie_time(std::size_t k) const;

    Image strip(StripLayout* layout = nullptr);
    // A stored frame near t at the single-frame size (render.width x render.height).
    Image frame(double t, FrameLayout* layout = nullptr);
    // The movie's frame k at the movie size (positions interpolated between stored frames);
    // valid until the next call.
    const Image& movie_frame(std::size_t k);
    // Renders the movie to MP4 and/or GIF and writes the poster (the first frame).
    void movie(const std::string& mp4, const std::string& gif, const std::string& poster,
               const std::function<void(double)>& progress = {});

    Snapshot stored_snapshot(std::size_t frame, const FrameBlock& block, const std::string& letter);
    Snapshot interpolated_snapshot(double t, const FrameBlock& block);
    // The output's width and (optional) panel height in pixels, at the size scale.
    std::pair<int, std::optional<int>> scaled_size() const;
    // The display list drawn into an image of width x height pixels.
    Image draw_list(int width, int height);
    ParticleView stored_view(const FrameBlock& b, std::size_t f, std::size_t k) const;
    void add_trail(ParticleView& pv, const FrameBlock& b, std::size_t k, std::size_t newest,
                   double L) const;

    int supersample() const { return ss_; }
    int png_dpi() const { return opt_publication_ ? kPublicationDpi : 0; }

  private:
    RunData data_;
    Scene::Render opt_;
    bool opt_publication_ = false;
    int ss_ = 1, size_scale_ = 1;
    Settings settings_;
    std::size_t id_span_ = 0;  // largest particle id + 1
    std::vector<int> slot_;    // add_collisions: where each id sits in a snapshot
    std::unique_ptr<FontAtlas> fonts_;
    std::unique_ptr<Canvas> canvas_;
    DisplayList list_;
    FrameBlock movie_block_;
    Image movie_image_;

    void resolve(const RenderOptions& options);
    void ensure_gl();
    void add_collisions(Snapshot& snap, double t0, double t1, double fade_from, double fade);
    const FrameBlock& movie_block_for(std::size_t first_needed, std::size_t last_needed);
};

// `bedload render`: validates every input and output first, then writes each output through
// a part file. Empty paths are outputs not wanted. Returns the files written.
struct RenderJob {
    std::string run;
    RenderOptions options;
    std::string strip, frame, movie, gif, poster;
    std::optional<double> time;  // of the single frame
    std::function<void(double)> progress;
};
std::vector<std::string> run_render_job(const RenderJob& job);

}  // namespace bedload::render
