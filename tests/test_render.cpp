// The renderer (docs/render.md): pixel probes on synthetic run files, the strip's layout, movies,
// determinism and the bad inputs.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "render/color.hpp"
#include "render/render.hpp"

using namespace bedload;
using namespace bedload::render;
namespace fs = std::filesystem;

namespace {

constexpr double kD = 0.004;    // grain diameter [m]
constexpr double kL = 0.1;      // domain length [m], 25 d
constexpr double kSpeed = 0.2;  // approach speed of the colliding pair [m/s]

// Three particles at rest in still water (no forces) above the bed, one of them straddling x = 0.
const char* kStill = R"(
scene: still
mode: group
sediment: {diameter: 0.004}
flow: {u_star: 0.0}
particles:
  initial:
    - {x: 0.03, y: 0.01, u: 0.0, v: 0.0}
    - {x: 0.0008, y: 0.02, u: 0.0, v: 0.0}
    - {x: 0.07, y: 0.012, u: 0.0, v: 0.0}
domain: {length: 0.1}
effects: [bed_rebound, periodic_x]
run: {t_end: 0.3, spin_up: 0.0, block: 0.1, min_blocks: 3, output_stride: 5}
)";

// A head-on pair: centres 0.02 m apart closing at 0.4 m/s touch at t = 0.04 s, x = 0.03 m.
const char* kCollide = R"(
scene: collide
mode: group
sediment: {diameter: 0.004}
flow: {u_star: 0.0}
particles:
  initial:
    - {x: 0.02, y: 0.01, u: 0.2, v: 0.0}
    - {x: 0.04, y: 0.01, u: -0.2, v: 0.0}
domain: {length: 0.1}
effects: [particle_collisions, periodic_x]
run: {t_end: 0.3, spin_up: 0.0, block: 0.1, min_blocks: 3, output_stride: 5}
)";

class RenderTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_ = fs::temp_directory_path() / ("bedload_test_render_" + std::to_string(getpid()));
        fs::create_directories(dir_);
        write_run(kStill, still());
        write_run(kCollide, collide());
        // An HDF5 file that is not a run file.
        H5::H5File f(other().string(), H5F_ACC_TRUNC);
        f.createGroup("/data");
    }
    static void TearDownTestSuite() { fs::remove_all(dir_); }

    // Through the CLI: a run file written in this process would stay open (and locked)
    // here while the CLI tests read it.
    static void write_run(const char* yaml, const fs::path& path) {
        const fs::path scene = path.string() + ".yaml";
        std::ofstream(scene) << yaml;
        const std::string cmd = std::string(BEDLOAD_BINARY) + " run " + scene.string() + " -o " +
                                path.string() + " >/dev/null";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    static fs::path still() { return dir_ / "still.h5"; }
    static fs::path collide() { return dir_ / "collide.h5"; }
    static fs::path other() { return dir_ / "other.h5"; }
    static fs::path out(const std::string& name) { return dir_ / name; }

    static fs::path dir_;
};
fs::path RenderTest::dir_;

RenderOptions by_id(std::vector<std::string> more = {}) {
    RenderOptions o;
    o.overrides = {"render.color_by=id"};
    o.overrides.insert(o.overrides.end(), more.begin(), more.end());
    return o;
}

bool near(Rgba a, Rgba b, int tol = 3) {
    return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

Rgba probe(const Image& img, double x, double y) {
    return img.at(int(std::floor(x)), int(std::floor(y)));
}

// Pixels in a box darker than mid grey: ink.
int ink(const Image& img, const Rect& r) {
    int n = 0;
    for (int y = int(r.y0); y < int(std::ceil(r.y1)); ++y)
        for (int x = int(r.x0); x < int(std::ceil(r.x1)); ++x) {
            const Rgba c = img.at(x, y);
            if (c.r + c.g + c.b < 3 * 128) ++n;
        }
    return n;
}

// Pixels in a box near the collision red.
int red(const Image& img, const Rect& r) {
    int n = 0;
    for (int y = int(r.y0); y < int(std::ceil(r.y1)); ++y)
        for (int x = int(r.x0); x < int(std::ceil(r.x1)); ++x)
            if (near(img.at(x, y), palette::collision, 40)) ++n;
    return n;
}

struct Result {
    int status = 0;
    std::string err;
};

// Runs the bedload binary with `args` (and an optional environment prefix), capturing stderr.
Result run_cli(const std::string& args, const std::string& env = "") {
    const fs::path err =
        fs::temp_directory_path() / ("bedload_test_render_err_" + std::to_string(getpid()));
    const std::string cmd =
        env + " " + std::string(BEDLOAD_BINARY) + " " + args + " >/dev/null 2>" + err.string();
    const int raw = std::system(cmd.c_str());
    Result r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    r.err = ss.str();
    fs::remove(err);
    return r;
}

std::string bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string ffprobe(const fs::path& file, const std::string& entries) {
    const std::string cmd =
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=" + entries +
        " -of csv=p=0 " + file.string();
    std::string text;
    if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[256];
        while (fgets(buf, sizeof buf, p)) text += buf;
        pclose(p);
    }
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    return text;
}

// No file under the target name and no part file beside it.
void expect_no_output(const fs::path& target) {
    EXPECT_FALSE(fs::exists(target)) << target;
    EXPECT_FALSE(fs::exists(target.string() + ".part")) << target;
}

void expect_one_line_error(const Result& r, const std::string& fragment) {
    EXPECT_NE(r.status, 0);
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // exactly one line
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
}

}  // namespace

TEST_F(RenderTest, ParticleColourAtItsPixelAndBackgroundElsewhere) {
    Renderer r(still().string(), by_id());
    FrameLayout L;
    const Image img = r.frame(0.1, &L);
    const PlotGeometry& g = L.plot;
    const double d_px = kD * g.scale;
    ASSERT_GT(d_px, 20.0);  // big enough to probe inside a disk
    // Left of the centre, clear of the number and of the outline.
    EXPECT_TRUE(near(probe(img, g.px(0.03) - 0.3 * d_px, g.py(0.01)), id_color(0)));
    EXPECT_TRUE(near(probe(img, g.px(0.07) - 0.3 * d_px, g.py(0.012)), id_color(2)));
    // Empty water between and above the particles.
    EXPECT_EQ(probe(img, g.px(0.05), g.py(0.01)), palette::water);
    EXPECT_EQ(probe(img, g.px(0.03), g.py(0.025)), palette::water);
    // A particle is a disk, not a square: its bounding-box corner is background.
    EXPECT_EQ(probe(img, g.px(0.03) - 0.45 * d_px, g.py(0.01) - 0.45 * d_px), palette::water);
}

TEST_F(RenderTest, BedIsARowOfGrainsBelowTheCrest) {
    Renderer r(still().string(), by_id());
    FrameLayout L;
    const Image img = r.frame(0.1, &L);
    const PlotGeometry& g = L.plot;
    // Grains of diameter d, touching, centred at y = -d/2 and x = (k + 1/2) d.
    for (int k : {3, 10, 20}) {
        const double centre = (k + 0.5) * kD;
        EXPECT_TRUE(near(probe(img, g.px(centre), g.py(-0.25 * kD)), palette::grain)) << k;
        // Above the crest y = 0: water; in the dip where two grains touch: water too.
        EXPECT_EQ(probe(img, g.px(centre), g.py(0.1 * kD)), palette::water) << k;
        EXPECT_EQ(probe(img, g.px(k * kD), g.py(-0.15 * kD)), palette::water) << k;
    }
}

TEST_F(RenderTest, SpeedColourFollowsViridis) {
    // In still water speeds are in m/s; particle 0 of the colliding pair moves at 0.2 m/s.
    RenderOptions o;
    o.overrides = {"render.speed_max_ustar=0.4"};
    Renderer r(collide().string(), o);
    FrameLayout L;
    const Image img = r.frame(0.0, &L);
    const PlotGeometry& g = L.plot;
    const double d_px = kD * g.scale;
    EXPECT_TRUE(near(probe(img, g.px(0.02) - 0.3 * d_px, g.py(0.01)), viridis(kSpeed / 0.4)));
}

TEST_F(RenderTest, StraddlingParticleOnBothEdges) {
    Renderer r(still().string(), by_id());
    FrameLayout L;
    const Image img = r.frame(0.1, &L);
    const PlotGeometry& g = L.plot;
    const double d_px = kD * g.scale, y = g.py(0.02);
    // The particle at x = 0.2 d reaches 0.3 d past x = 0: its image shows at x = L.
    EXPECT_TRUE(near(probe(img, g.box.x0 + 0.05 * d_px, y + 0.3 * d_px), id_color(1)));
    EXPECT_TRUE(near(probe(img, g.box.x1 - 0.15 * d_px, y), id_color(1)));
    // Just beyond its reach on the right, water again.
    EXPECT_EQ(probe(img, g.box.x1 - 0.45 * d_px, y), palette::water);
}

TEST_F(RenderTest, ViewWindowMapsItsRangeOntoThePlot) {
    RenderOptions o = by_id();
    o.view = std::make_pair(0.02, 0.04);  // around particle 0 only
    Renderer r(still().string(), o);
    FrameLayout L;
    const Image img = r.frame(0.1, &L);
    EXPECT_NEAR(L.plot.px(0.02), L.plot.box.x0, 1e-9);
    EXPECT_NEAR(L.plot.px(0.04), L.plot.box.x1, 1.0);
    const double d_px = kD * L.plot.scale;
    EXPECT_GT(d_px, 100.0);  // five times the whole-domain scale
    EXPECT_TRUE(near(probe(img, L.plot.px(0.03) - 0.3 * d_px, L.plot.py(0.01)), id_color(0)));
    // The straddling particle is outside this view: nothing of it at the left edge.
    EXPECT_EQ(probe(img, L.plot.box.x0 + 2, L.plot.py(0.02)), palette::water);
    RenderOptions bad;
    bad.view = std::make_pair(0.05, 0.2);
    EXPECT_THROW(Renderer(still().string(), bad), InputError);
}

TEST_F(RenderTest, FrameLettersAreDrawn) {
    RenderOptions o;
    o.overrides = {"render.width=640"};
    Renderer r(still().string(), o);
    StripLayout L;
    const Image img = r.strip(&L);
    ASSERT_EQ(L.labels.size(), 16u);
    // Dark ink covers a good part of each letter's box (even an I's).
    for (const Rect& box : L.labels) EXPECT_GT(ink(img, box), 0.15 * box.width() * box.height());
    // The letters differ: the boxes of A and B hold different pixels.
    const Rect a = L.labels[0], b = L.labels[1];
    int differ = 0;
    for (int y = 0; y < int(a.height()); ++y)
        for (int x = 0; x < int(std::min(a.width(), b.width())); ++x)
            if (!(img.at(int(a.x0) + x, int(a.y0) + y) == img.at(int(b.x0) + x, int(b.y0) + y)))
                ++differ;
    EXPECT_GT(differ, 10);
    // Between the letter column and the plot, below the time, there is no ink.
    const Rect& first = L.plots[0].box;
    EXPECT_EQ(ink(img, {a.x0, first.y1 - 6, a.x1, first.y1}), 0);
}

TEST_F(RenderTest, StripSizeForNFrames) {
    const auto strip_of = [&](int frames, int width) {
        Renderer r(still().string(),
                   by_id({"render.frames=" + std::to_string(frames), "render.interval=0.01",
                          "render.width=" + std::to_string(width)}));
        StripLayout L;
        const Image img = r.strip(&L);
        EXPECT_EQ(img.width, width);
        EXPECT_EQ(img.height, L.height);
        EXPECT_EQ(int(L.plots.size()), frames);
        return L;
    };
    const StripLayout four = strip_of(4, 800), eight = strip_of(8, 800);
    const double pitch = four.plots[1].box.y0 - four.plots[0].box.y0;
    EXPECT_GT(pitch, four.plots[0].box.height());
    EXPECT_EQ(eight.height - four.height, int(std::lround(4 * pitch)));
    // The plots stack without overlap, each of the same height.
    for (std::size_t k = 1; k < eight.plots.size(); ++k) {
        EXPECT_GE(eight.plots[k].box.y0, eight.plots[k - 1].box.y1);
        EXPECT_EQ(eight.plots[k].box.height(), eight.plots[0].box.height());
    }
    // Another width is kept exactly.
    strip_of(2, 333);
}

TEST_F(RenderTest, CollisionMarkedInItsFrameOnly) {
    // Frames every 0.02 s from t = 0: the contact at t = 0.04 s falls in frame C only.
    Renderer r(collide().string(), by_id({"render.start=0", "render.frames=5"}));
    ASSERT_FALSE(r.data().collisions().empty());
    const Collision c = r.data().collisions().front();
    EXPECT_NEAR(c.t, 0.04, 0.003);
    EXPECT_NEAR(c.x, 0.03, 0.001);
    StripLayout L;
    const Image img = r.strip(&L);
    const auto reds = [&](int k) {
        const PlotGeometry& g = L.plots[std::size_t(k)];
        const double d_px = kD * g.scale;
        return red(img, {g.px(c.x) - d_px, g.py(c.y) - d_px, g.px(c.x) + d_px, g.py(c.y) + d_px});
    };
    EXPECT_GT(reds(2), 30);
    EXPECT_EQ(reds(0), 0);
    EXPECT_EQ(reds(1), 0);
    EXPECT_EQ(reds(3), 0);
}

TEST_F(RenderTest, TrailsShowPastPositions) {
    // At t = 0.03 s particle 0 has come from x = 0.02 m; its trail lies behind it.
    const auto left_of_particle = [&](int trails) {
        Renderer r(collide().string(), by_id({"render.trails=" + std::to_string(trails)}));
        FrameLayout L;
        const Image img = r.frame(0.03, &L);
        const PlotGeometry& g = L.plot;
        const double d_px = kD * g.scale, x = 0.02 + kSpeed * 0.03;
        return probe(img, g.px(x) - 0.9 * d_px, g.py(0.01));
    };
    EXPECT_EQ(left_of_particle(0), palette::water);
    EXPECT_FALSE(left_of_particle(3) == palette::water);
}

TEST_F(RenderTest, MovieInterpolatesBetweenStoredFrames) {
    // Stored frames are 0.01 s apart; the movie samples every 0.0025 s from t = 0.
    Renderer r(collide().string(), by_id({"render.movie_start=0", "render.movie_stop=0.02",
                                          "render.fps=40", "render.movie_speed=0.1"}));
    ASSERT_EQ(r.movie_frames(), 9u);
    EXPECT_NEAR(r.movie_time(3), 0.0075, 1e-12);
    const Image& img = r.movie_frame(3);
    const FrameLayout L = layout_frame(r.settings(), img.width, img.height);
    const double d_px = kD * L.plot.scale, x = 0.02 + kSpeed * 0.0075;
    // Both edges of the interpolated disk (an eighth of a diameter in from each side).
    EXPECT_TRUE(near(probe(img, L.plot.px(x) - 0.38 * d_px, L.plot.py(0.01)), id_color(0)));
    EXPECT_TRUE(near(probe(img, L.plot.px(x) + 0.38 * d_px, L.plot.py(0.01)), id_color(0)));
}

TEST_F(RenderTest, Mp4HasTheExpectedFramesAndPosterBesideIt) {
    const fs::path mp4 = out("m.mp4"), poster = out("poster.png");
    const Result res = run_cli("render " + still().string() + " --movie " + mp4.string() +
                               " --movie-start 0 --movie-stop 0.1 --fps 20 --movie-speed 0.5"
                               " --movie-width 320 --movie-height 96");
    ASSERT_EQ(res.status, 0) << res.err;
    // floor(0.1 s * 20 / 0.5) + 1 frames.
    EXPECT_EQ(ffprobe(mp4, "codec_name,pix_fmt,width,height,nb_read_frames"),
              "h264,320,96,yuv420p,5");
    const Image p = read_png(poster.string());
    EXPECT_EQ(p.width, 320);
    EXPECT_EQ(p.height, 96);
    fs::remove(mp4);
    fs::remove(poster);
}

TEST_F(RenderTest, GifHasTheExpectedFrames) {
    const fs::path gif = out("m.gif");
    const Result res = run_cli("render " + still().string() + " --gif " + gif.string() +
                               " --movie-start 0 --movie-stop 0.05 --fps 20 --movie-speed 0.5"
                               " --movie-width 160 --movie-height 64");
    ASSERT_EQ(res.status, 0) << res.err;
    EXPECT_EQ(ffprobe(gif, "codec_name,width,height,nb_read_frames"), "gif,160,64,3");
    EXPECT_FALSE(fs::exists(out("poster.png")));  // a poster goes beside an MP4 only
    fs::remove(gif);
}

TEST_F(RenderTest, TwoRendersAreByteIdentical) {
    const fs::path a = out("a.png"), b = out("b.png"), fa = out("fa.png"), fb = out("fb.png");
    const std::string opts = " --frames 4 --trails 2 --arrows --width 480";
    ASSERT_EQ(run_cli("render " + collide().string() + " --strip " + a.string() + " --frame " +
                      fa.string() + " --time 0.04" + opts)
                  .status,
              0);
    ASSERT_EQ(run_cli("render " + collide().string() + " --strip " + b.string() + " --frame " +
                      fb.string() + " --time 0.04" + opts)
                  .status,
              0);
    EXPECT_EQ(bytes(a), bytes(b));
    EXPECT_EQ(bytes(fa), bytes(fb));
    EXPECT_GT(bytes(a).size(), 1000u);
    // Something changes the bytes: another time, another frame.
    ASSERT_EQ(
        run_cli("render " + collide().string() + " --frame " + fb.string() + " --time 0.06" + opts)
            .status,
        0);
    EXPECT_NE(bytes(fa), bytes(fb));
}

TEST_F(RenderTest, PublicationModeTriplesThePixelsAt600Dpi) {
    const fs::path normal = out("n.png"), pub = out("p.png");
    ASSERT_EQ(run_cli("render " + still().string() + " --frame " + normal.string() +
                      " --time 0.1 --width 480")
                  .status,
              0);
    ASSERT_EQ(run_cli("render " + still().string() + " --frame " + pub.string() +
                      " --time 0.1 --width 480 --publication")
                  .status,
              0);
    const Image n = read_png(normal.string()), p = read_png(pub.string());
    EXPECT_EQ(p.width, 3 * n.width);
    EXPECT_NEAR(p.height, 3 * n.height, 3);
    // 600 dpi = 23622 pixels per metre in the pHYs chunk.
    const std::string png = bytes(pub);
    const auto at = png.find("pHYs");
    ASSERT_NE(at, std::string::npos);
    const auto u = [&](std::size_t k) { return std::uint32_t(std::uint8_t(png[k])); };
    EXPECT_EQ(u(at + 4) << 24 | u(at + 5) << 16 | u(at + 6) << 8 | u(at + 7), 23622u);
    EXPECT_EQ(bytes(normal).find("pHYs"), std::string::npos);
}

TEST_F(RenderTest, MissingFileIsAOneLineError) {
    const fs::path target = out("missing.png");
    expect_one_line_error(
        run_cli("render " + out("nope.h5").string() + " --strip " + target.string()),
        "no such file");
    expect_no_output(target);
}

TEST_F(RenderTest, HdfFileThatIsNotARunIsAOneLineError) {
    const fs::path target = out("other.png");
    expect_one_line_error(run_cli("render " + other().string() + " --strip " + target.string()),
                          "not a bedload run file");
    expect_no_output(target);
}

TEST_F(RenderTest, TimeWindowOutsideTheRunIsAOneLineError) {
    const fs::path strip = out("late.png"), frame = out("late_frame.png"), movie = out("late.mp4");
    expect_one_line_error(
        run_cli("render " + still().string() + " --strip " + strip.string() + " --start 0.2"),
        "outside the stored frames");
    expect_no_output(strip);
    expect_one_line_error(
        run_cli("render " + still().string() + " --frame " + frame.string() + " --time 5"),
        "outside the stored frames");
    expect_no_output(frame);
    expect_one_line_error(run_cli("render " + still().string() + " --movie " + movie.string() +
                                  " --movie-start 0.1 --movie-stop 9"),
                          "outside the stored frames");
    expect_no_output(movie);
    // A valid strip asked together with an invalid movie is not written either.
    expect_one_line_error(run_cli("render " + still().string() + " --strip " + strip.string() +
                                  " --movie " + movie.string() + " --movie-start 7"),
                          "outside the stored frames");
    expect_no_output(strip);
    expect_no_output(out("poster.png"));
}

TEST_F(RenderTest, MissingFfmpegNamesTheDebianPackage) {
    const fs::path empty = out("empty_path");
    fs::create_directories(empty);
    const fs::path strip = out("noff.png"), movie = out("noff.mp4");
    expect_one_line_error(run_cli("render " + still().string() + " --strip " + strip.string() +
                                      " --movie " + movie.string(),
                                  "PATH=" + empty.string()),
                          "Debian package 'ffmpeg'");
    expect_no_output(movie);
    expect_no_output(strip);
}

TEST_F(RenderTest, BadOptionsAreOneLineErrors) {
    const fs::path movie = out("odd.mp4");
    expect_one_line_error(
        run_cli("render " + still().string() + " --movie " + movie.string() + " --movie-width 321"),
        "even");
    expect_no_output(movie);
    expect_one_line_error(run_cli("render " + still().string() + " --strip " +
                                  out("x.png").string() + " --frames 99"),
                          "--frames");
    expect_one_line_error(run_cli("render " + still().string()), "nothing to render");
    expect_one_line_error(
        run_cli("render " + still().string() + " --frame " + out("x.png").string()), "--time");
    expect_one_line_error(
        run_cli("render " + still().string() + " --strip " + out("nodir/x.png").string()),
        "does not exist");
}
