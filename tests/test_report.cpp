// The validation report (issue 5): a real browser loads it, the PDF has content on every
// page, figures are complete and restylable, bad input gets a one-line error, and an
// incomplete run is shown in red and never averaged in.
#include <H5Cpp.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "report/analysis.hpp"
#include "report/bench_targets.hpp"
#include "report/figures.hpp"
#include "report/inputs.hpp"
#include "report/plots.hpp"
#include "report/svg.hpp"
#include "report/util.hpp"

namespace fs = std::filesystem;
using namespace bedload::report;

namespace {

const std::string kBin = BEDLOAD_BINARY;
const std::string kSrc = BEDLOAD_SOURCE_DIR;

struct Result {
    int code = 0;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Runs a shell command, capturing stdout and stderr apart.
Result sh(const std::string& cmd, const fs::path& scratch) {
    const fs::path o = scratch / "cmd.out", e = scratch / "cmd.err";
    const int st =
        std::system(("(" + cmd + ") >'" + o.string() + "' 2>'" + e.string() + "'").c_str());
    Result r;
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
}

std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> v;
    std::stringstream ss(s);
    std::string l;
    while (std::getline(ss, l))
        if (!l.empty()) v.push_back(l);
    return v;
}

// A binary PGM (P5, 8 bit), as written by pdftoppm -gray and ffmpeg.
struct Gray {
    int w = 0, h = 0;
    std::vector<unsigned char> px;
};
Gray read_pgm(const fs::path& p) {
    const std::string s = slurp(p);
    Gray g;
    std::size_t pos = 0;
    auto token = [&]() {
        while (pos < s.size()) {
            if (s[pos] == '#') {
                while (pos < s.size() && s[pos] != '\n') ++pos;
            } else if (std::isspace(static_cast<unsigned char>(s[pos]))) {
                ++pos;
            } else {
                break;
            }
        }
        const std::size_t start = pos;
        while (pos < s.size() && !std::isspace(static_cast<unsigned char>(s[pos]))) ++pos;
        return s.substr(start, pos - start);
    };
    if (token() != "P5") return g;
    g.w = std::stoi(token());
    g.h = std::stoi(token());
    const int maxval = std::stoi(token());
    ++pos;
    if (maxval != 255 || s.size() < pos + std::size_t(g.w) * std::size_t(g.h)) return Gray{};
    g.px.assign(s.begin() + std::ptrdiff_t(pos), s.begin() + std::ptrdiff_t(pos) + g.w * g.h);
    return g;
}
// Fraction of pixels darker than near-white, and the number of distinct grey levels.
std::pair<double, int> ink(const Gray& g) {
    if (g.px.empty()) return {0.0, 0};
    std::size_t dark = 0;
    std::set<int> levels;
    for (unsigned char c : g.px) {
        if (c < 235) ++dark;
        levels.insert(c);
    }
    return {double(dark) / double(g.px.size()), int(levels.size())};
}

const char* kChromium =
    "chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
    "--disable-component-update --disable-sync --no-first-run --no-default-browser-check";

void set_incomplete(const fs::path& file) {
    H5::H5File f(file.string(), H5F_ACC_RDWR);
    H5::Group root = f.openGroup("/");
    const std::uint8_t zero = 0;
    root.removeAttr("complete");
    root.createAttribute("complete", H5::PredType::NATIVE_UINT8, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_UINT8, &zero);
    H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
    root.removeAttr("status");
    const char* status = "interrupted";
    root.createAttribute("status", t, H5::DataSpace(H5S_SCALAR)).write(t, &status);
}

// Everything the report tests share, built once per binary (ctest runs each test in its own
// process, in parallel): run files, media, and three reports.
struct Fixture {
    fs::path base, single, group, incomplete, media, full, extras, partial, sweep, study, checks,
        bench;
    bool ok = false;
    std::string why;
};

Fixture build_fixture() {
    Fixture fx;
    fx.base = fs::path(kBin).parent_path().parent_path() / "test-report";
    fs::create_directories(fx.base);
    fx.single = fx.base / "single.h5";
    fx.group = fx.base / "group.h5";
    fx.incomplete = fx.base / "incomplete.h5.part";
    fx.media = fx.base / "media";
    fx.full = fx.base / "report-full";
    fx.extras = fx.base / "report-extras";
    fx.partial = fx.base / "report-incomplete";
    fx.sweep = fx.base / "sweep";
    fx.study = fx.base / "study";
    fx.checks = fx.base / "checks.json";
    fx.bench = fx.base / "bench.json";
    const int lock = open((fx.base / "lock").c_str(), O_CREAT | O_RDWR, 0644);
    flock(lock, LOCK_EX);
    struct stat st {};
    stat(kBin.c_str(), &st);
    const std::string stamp = std::to_string(st.st_mtime) + " " + std::to_string(st.st_size);
    const fs::path stamp_file = fx.base / "stamp";
    // A failure is remembered for this binary too, so the other test processes fail fast.
    auto fail = [&](const std::string& why) {
        std::ofstream(stamp_file) << "FAILED " << stamp << "\n" << why;
        fx.why = why;
        flock(lock, LOCK_UN);
        close(lock);
        return fx;
    };
    const std::string previous = fs::exists(stamp_file) ? slurp(stamp_file) : "";
    if (previous.rfind("FAILED " + stamp + "\n", 0) == 0) {
        fx.why = previous.substr(previous.find('\n') + 1);
        flock(lock, LOCK_UN);
        close(lock);
        return fx;
    }
    if (previous != stamp) {
        fs::remove(stamp_file);
        for (const auto& p : {fx.media, fx.full, fx.extras, fx.partial, fx.sweep, fx.study})
            fs::remove_all(p);
        fs::create_directories(fx.media);
        fs::create_directories(fx.sweep);
        fs::create_directories(fx.study);
        const fs::path scratch = fx.base;
        const std::string b = "'" + kBin + "'";
        for (const auto& [cfg, out] :
             {std::pair{"table1_single", fx.single}, std::pair{"table1_group", fx.group}}) {
            fs::remove(out);
            auto r =
                sh(b + " run '" + kSrc + "/configs/" + cfg + ".yaml' -o '" + out.string() + "'",
                   scratch);
            if (r.code != 0) return fail("run " + std::string(cfg) + ": " + r.err);
        }
        fs::copy_file(fx.group, fx.incomplete, fs::copy_options::overwrite_existing);
        set_incomplete(fx.incomplete);
        // Media stand-ins for the renderer's outputs.
        auto r =
            sh("ffmpeg -loglevel error -y -f lavfi -i testsrc=size=640x480:rate=10 -t 1 -pix_fmt "
               "yuv420p "
               "-c:v libx264 '" +
                   (fx.media / "movie.mp4").string() +
                   "' && "
                   "ffmpeg -loglevel error -y -f lavfi -i testsrc=size=640x480 -frames:v 1 '" +
                   (fx.media / "poster.png").string() +
                   "' && "
                   "ffmpeg -loglevel error -y -f lavfi -i testsrc=size=1280x400 -frames:v 1 '" +
                   (fx.media / "strip.png").string() + "'",
               scratch);
        if (r.code != 0) return fail("ffmpeg: " + r.err);
        // A two-point sweep, a study, hard-case results (one failing) and a benchmark.
        for (const auto& [name, set] : {std::pair{"bed.e@0.65", "bed.e=0.65"},
                                        std::pair{"particles.f_p@0.9", "particles.f_p=0.9"}}) {
            r = sh(b + " run '" + kSrc + "/configs/table1_group.yaml' -o '" +
                       (fx.sweep / (std::string(name) + ".h5")).string() +
                       "' --set output.trajectories=false --set " + set,
                   scratch);
            if (r.code != 0) return fail("sweep run: " + r.err);
        }
        std::ofstream(fx.sweep / "sweep.json")
            << R"({"runs": [{"file": "bed.e@0.65.h5", "key": "bed.e", "value": 0.65},)"
            << R"( {"file": "particles.f_p@0.9.h5", "key": "particles.f_p", "value": 0.9}]})";
        std::ofstream(fx.study / "accuracy.json")
            << R"([{"integrator": "rk4", "dt": 0.002, "contact_timing": "paper", "pdf_l1_error": 0.02, "wall_s_per_sim_s": 0.004},)"
            << R"( {"integrator": "rk4", "dt": 0.001, "contact_timing": "ordered", "pdf_l1_error": 0.008, "wall_s_per_sim_s": 0.009},)"
            << R"( {"integrator": "euler", "dt": 0.002, "contact_timing": "paper", "pdf_l1_error": 0.09, "wall_s_per_sim_s": 0.002}])";
        std::ofstream(fx.study / "accuracy.csv")
            << "integrator,dt,contact_timing,pdf_l1_error,wall_s_per_sim_s\nrk4,0.002,paper,0.02,0."
               "004\n"
               "rk4,0.001,ordered,0.008,0.009\neuler,0.002,paper,0.09,0.002\n";
        std::ofstream(fx.checks)
            << R"([{"case": "head-on", "check": "momentum", "value": 1e-16, "tolerance": 1e-12, "pass": true},)"
            << R"( {"case": "stiff drag", "check": "bounded energy", "value": 3.5, "tolerance": 1.0, "pass": false}])";
        std::ofstream(fx.bench)
            << R"({"context": {"date": "2024-01-01T00:00:00", "host_name": "ci", "num_cpus": 2},)"
            << R"( "benchmarks": [)"
            << R"({"name": "Step/bare_kernel/1000/real_time", "run_type": "iteration", "real_time": 7.0, "time_unit": "us", "items_per_second": 1.4e8},)"
            << R"({"name": "Step/full_physics/1000/real_time", "run_type": "iteration", "real_time": 30.0, "time_unit": "us", "items_per_second": 3.3e7},)"
            << R"({"name": "Step/full_physics/100000/real_time", "run_type": "iteration", "real_time": 3.2, "time_unit": "ms", "items_per_second": 3.1e7},)"
            << R"({"name": "Effects/all/1000", "run_type": "iteration", "real_time": 40.0, "time_unit": "us", "items_per_second": 2.5e7},)"
            << R"({"name": "Effects/no_drag/1000", "run_type": "iteration", "real_time": 25.0, "time_unit": "us", "items_per_second": 4.0e7},)"
            << R"({"name": "Step/full_physics_shuffled/1000000/real_time", "run_type": "iteration", "error_occurred": true, "error_message": "skipped: too slow here"}]})";
        const std::string runs =
            " --single '" + fx.single.string() + "' --group '" + fx.group.string() + "'";
        r = sh(b + " report" + runs + " --media '" + fx.media.string() + "' -o '" +
                   fx.full.string() + "'",
               scratch);
        if (r.code != 0) return fail("report (full): " + r.err);
        r = sh(b + " report" + runs + " --sweep '" + fx.sweep.string() + "' --study '" +
                   fx.study.string() + "' --checks '" + fx.checks.string() + "' --bench '" +
                   fx.bench.string() + "' --no-pdf --rerun-limit 0 -o '" + fx.extras.string() + "'",
               scratch);
        if (r.code != 0) return fail("report (extras): " + r.err);
        r = sh(b + " report --single '" + fx.single.string() + "' --group '" +
                   fx.incomplete.string() + "' --no-pdf --rerun-limit 0 -o '" +
                   fx.partial.string() + "'",
               scratch);
        if (r.code != 0) return fail("report (incomplete): " + r.err);
        std::ofstream(stamp_file) << stamp;
    }
    fx.ok = true;
    flock(lock, LOCK_UN);
    close(lock);
    return fx;
}

const Fixture& fixture() {
    static const Fixture fx = build_fixture();
    return fx;
}

#define NEED_FIXTURE()             \
    const Fixture& fx = fixture(); \
    ASSERT_TRUE(fx.ok) << "report fixture failed: " << fx.why

fs::path scratch_dir(const std::string& name) {
    const fs::path p =
        fs::path(kBin).parent_path().parent_path() / "test-report" / ("scratch-" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

// Every src=, href= and poster= of the page that is not an in-page anchor.
std::vector<std::string> references(const std::string& html) {
    std::vector<std::string> refs;
    const std::regex re(R"re(\s(?:src|href|poster)="([^"]*)")re");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
         ++it) {
        const std::string r = (*it)[1];
        if (!r.empty() && r[0] != '#') refs.push_back(r);
    }
    return refs;
}

}  // namespace

TEST(ReportBrowser, EveryReferenceResolvesAndNothingLogsToTheConsole) {
    NEED_FIXTURE();
    const fs::path dir = fx.full;
    const std::string html = slurp(dir / "index.html");
    // Statically, in every report: each reference is relative, inside the report directory,
    // and exists (scene files, figure files, media).
    for (const fs::path& d : {fx.full, fx.extras, fx.partial}) {
        const auto refs = references(slurp(d / "index.html"));
        EXPECT_GE(refs.size(), 20u) << d;
        for (const auto& r : refs) {
            EXPECT_EQ(r.find("://"), std::string::npos)
                << r << ": the report must be self-contained";
            EXPECT_NE(r[0], '/') << r;
            EXPECT_EQ(r.find(".."), std::string::npos) << r;
            EXPECT_TRUE(fs::exists(d / r)) << d << ": " << r << " does not resolve";
        }
    }
    // In the browser: every image decodes, the video loads its metadata, the poster decodes.
    const fs::path probe = dir / "probe.html";
    std::string page = html;
    const std::string script = R"(<script>
window.addEventListener('load', async () => {
  const bad = [];
  for (const img of document.images)
    if (!img.complete || img.naturalWidth === 0) bad.push('img ' + img.getAttribute('src'));
  const meta = (v) => new Promise((res) => {
    if (v.readyState >= 1) return res(true);
    v.addEventListener('loadedmetadata', () => res(true));
    v.addEventListener('error', () => res(false));
    setTimeout(() => res(v.readyState >= 1), 5000);
  });
  const videos = document.querySelectorAll('video');
  for (const v of videos) {
    if (!(await meta(v)) || v.error) bad.push('video ' + v.getAttribute('src'));
    const p = new Image();
    p.src = v.getAttribute('poster');
    try { await p.decode(); } catch (e) { bad.push('poster ' + v.getAttribute('poster')); }
  }
  document.title = 'PROBE ' + JSON.stringify({bad: bad, images: document.images.length,
    videos: videos.length, svgs: document.querySelectorAll('figure svg').length});
});
</script>)";
    page.insert(page.rfind("</body>"), script);
    { std::ofstream(probe) << page; }
    const fs::path s = scratch_dir("probe");
    const Result r = sh(std::string(kChromium) + " --user-data-dir='" + (s / "profile").string() +
                            "' --virtual-time-budget=15000 --dump-dom 'file://" +
                            fs::absolute(probe).string() + "'",
                        s);
    fs::remove(probe);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::smatch m = [&] {
        std::smatch mm;
        std::regex_search(r.out, mm, std::regex("<title>PROBE (.*?)</title>"));
        return mm;
    }();
    ASSERT_FALSE(m.empty()) << "the probe did not finish";
    std::string text = m[1];
    for (auto [from, to] : {std::pair{"&quot;", "\""}, std::pair{"&amp;", "&"}})
        for (std::size_t p = 0; (p = text.find(from, p)) != std::string::npos;)
            text.replace(p, std::strlen(from), to);
    const auto j = nlohmann::json::parse(text);
    EXPECT_TRUE(j["bad"].empty()) << j.dump();
    EXPECT_GE(j["images"].get<int>(), 2);  // the strip and the print-only poster
    EXPECT_EQ(j["videos"].get<int>(), 1);
    EXPECT_GE(j["svgs"].get<int>(), 6);
    // The page itself logs nothing: it has no script, so any console line is an error.
    const Result c =
        sh(std::string(kChromium) + " --user-data-dir='" + (s / "profile2").string() +
               "' --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom 'file://" +
               fs::absolute(dir / "index.html").string() + "'",
           s);
    ASSERT_EQ(c.code, 0) << c.err;
    for (const auto& l : lines(c.err)) EXPECT_EQ(l.find("CONSOLE"), std::string::npos) << l;
    EXPECT_NE(c.out.find("validation report"), std::string::npos);
}

TEST(ReportBrowser, ScreenshotIsNotBlank) {
    NEED_FIXTURE();
    const fs::path s = scratch_dir("shot");
    const Result r = sh(std::string(kChromium) + " --user-data-dir='" + (s / "profile").string() +
                            "' --hide-scrollbars --window-size=1200,2400 "
                            "--virtual-time-budget=5000 --screenshot='" +
                            (s / "shot.png").string() + "' 'file://" +
                            fs::absolute(fx.full / "index.html").string() +
                            "' && ffmpeg -loglevel error -y -i '" + (s / "shot.png").string() +
                            "' -pix_fmt gray '" + (s / "shot.pgm").string() + "'",
                        s);
    ASSERT_EQ(r.code, 0) << r.err;
    const Gray g = read_pgm(s / "shot.pgm");
    ASSERT_EQ(g.w, 1200);
    const auto [dark, levels] = ink(g);
    EXPECT_GT(dark, 0.02) << "the screenshot is nearly blank";
    EXPECT_LT(dark, 0.9) << "the screenshot is nearly black";
    EXPECT_GT(levels, 30) << "text and figures give many grey levels";
}

TEST(ReportPdf, A4PagesEachWithContent) {
    NEED_FIXTURE();
    const fs::path pdf = fx.full / "report.pdf";
    ASSERT_TRUE(fs::exists(pdf));
    const fs::path s = scratch_dir("pdf");
    const Result info = sh("pdfinfo '" + pdf.string() + "'", s);
    ASSERT_EQ(info.code, 0) << info.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(info.out, m, std::regex(R"(Pages:\s+(\d+))")));
    const int pages = std::stoi(m[1]);
    EXPECT_GE(pages, 6);
    ASSERT_TRUE(
        std::regex_search(info.out, m, std::regex(R"(Page size:\s+([\d.]+) x ([\d.]+) pts)")));
    EXPECT_NEAR(std::stod(m[1]), 595.3, 1.5);  // A4: 210 mm x 297 mm
    EXPECT_NEAR(std::stod(m[2]), 841.9, 1.5);
    const Result ras =
        sh("pdftoppm -r 30 -gray '" + pdf.string() + "' '" + (s / "page").string() + "'", s);
    ASSERT_EQ(ras.code, 0) << ras.err;
    int seen = 0;
    for (const auto& e : fs::directory_iterator(s)) {
        if (e.path().extension() != ".pgm") continue;
        ++seen;
        const auto [dark, levels] = ink(read_pgm(e.path()));
        EXPECT_GT(dark, 0.004) << e.path().filename() << " is blank";
        EXPECT_GT(levels, 8) << e.path().filename();
    }
    EXPECT_EQ(seen, pages);
    // The movie's poster frame is printed in the video's place.
    const std::string html = slurp(fx.full / "index.html");
    EXPECT_NE(html.find("class=\"print-only\" src=\"media/poster.png\""), std::string::npos);
}

TEST(ReportHtml, InlinedSvgIdsAreUniqueAndEveryReferenceResolves) {
    NEED_FIXTURE();
    const std::string html = slurp(fx.full / "index.html");
    const auto ids = svg_ids(html);
    std::set<std::string> unique;
    for (const auto& id : ids) EXPECT_TRUE(unique.insert(id).second) << "duplicate id " << id;
    EXPECT_GT(ids.size(), 50u);
    // gnuplot's fixed ids appear only prefixed.
    EXPECT_EQ(unique.count("gnuplot_canvas"), 0u);
    EXPECT_EQ(unique.count("gpPt0"), 0u);
    EXPECT_EQ(unique.count("fig7_existence_pdf-gnuplot_canvas"), 1u);
    int local = 0;
    for (const auto& r : svg_references(html)) {
        ++local;
        EXPECT_TRUE(unique.count(r)) << "reference #" << r << " has no target";
    }
    EXPECT_GT(local, 5);
}

TEST(SvgInline, PrefixesIdsAndTheirReferences) {
    const std::string g =
        "<?xml version=\"1.0\"?>\n<svg width=\"600\" height=\"400\" viewBox=\"0 0 600 400\">"
        "<g id=\"gnuplot_canvas\"><defs><path id='gpPt0' d='M0,0'/></defs>"
        "<use xlink:href='#gpPt0' x='1'/><rect fill=\"url(#gpPt0)\"/><a href=\"#elsewhere\"/>"
        "<g grid=\"x\"/></g></svg>";
    const std::string a = inline_svg(g, "a"), b = inline_svg(g, "b");
    EXPECT_EQ(a.find("<?xml"), std::string::npos);
    EXPECT_EQ(a.find("width=\"600\""), std::string::npos);
    EXPECT_NE(a.find("viewBox=\"0 0 600 400\""), std::string::npos);
    EXPECT_NE(a.find("id=\"a-gnuplot_canvas\""), std::string::npos);
    EXPECT_NE(a.find("id='a-gpPt0'"), std::string::npos);
    EXPECT_NE(a.find("xlink:href='#a-gpPt0'"), std::string::npos);
    EXPECT_NE(a.find("url(#a-gpPt0)"), std::string::npos);
    EXPECT_NE(a.find("href=\"#elsewhere\""),
              std::string::npos);                        // not an id of this SVG: untouched
    EXPECT_NE(a.find("grid=\"x\""), std::string::npos);  // "grid" is not "id"
    std::set<std::string> all;
    for (const auto& id : svg_ids(a + b)) EXPECT_TRUE(all.insert(id).second) << id;
    EXPECT_EQ(all.size(), 4u);
}

TEST(ReportFigures, EachFigureHasItsScriptDataAndThreeFormatsAndReRuns) {
    NEED_FIXTURE();
    const fs::path figs = fx.full / "figures";
    int n = 0;
    for (const auto& e : fs::directory_iterator(figs)) {
        if (e.path().extension() != ".gp") continue;
        ++n;
        for (const char* ext : {".dat", ".svg", ".pdf", ".png"}) {
            fs::path p = e.path();
            p.replace_extension(ext);
            EXPECT_TRUE(fs::exists(p) && fs::file_size(p) > 100) << p;
        }
    }
    EXPECT_GE(n, 6);
    // A user can restyle and re-run a script where it stands (here, a copy).
    const fs::path s = scratch_dir("regp");
    for (const char* ext : {".gp", ".dat"})
        fs::copy_file(figs / (std::string("fig7_existence_pdf") + ext),
                      s / (std::string("fig7_existence_pdf") + ext));
    { std::ofstream gp(s / "fig7_existence_pdf.gp", std::ios::app); }
    std::string script = slurp(s / "fig7_existence_pdf.gp");
    script.replace(script.find("lc rgb \"#D55E00\""), 16, "lc rgb \"#00AA00\"");
    std::ofstream(s / "fig7_existence_pdf.gp") << script;
    const Result r = sh("cd '" + s.string() + "' && gnuplot fig7_existence_pdf.gp", s);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* ext : {".svg", ".pdf", ".png"})
        EXPECT_TRUE(fs::exists(s / (std::string("fig7_existence_pdf") + ext))) << ext;
    const std::string svg = slurp(s / "fig7_existence_pdf.svg");
    // gnuplot writes colours as padded rgb() triplets.
    EXPECT_TRUE(std::regex_search(svg, std::regex(R"(rgb\(\s*0,\s*170,\s*0\))")))
        << "the restyled colour is drawn";
    // The data file is the run's profile: its first column is the bin centres in y/d.
    const std::string dat = slurp(figs / "fig7_existence_pdf.dat");
    EXPECT_NE(dat.find("y/d, p_single, se_single, p_group, se_group"), std::string::npos);
}

TEST(ReportHtml, IncompleteRunIsShownInRedAndLeftOut) {
    NEED_FIXTURE();
    const std::string html = slurp(fx.partial / "index.html");
    EXPECT_NE(html.find("<div class=\"banner bad\"><b>Incomplete or failed run"),
              std::string::npos);
    EXPECT_NE(html.find("incomplete run (status: interrupted)"), std::string::npos);
    EXPECT_NE(html.find("<tr class=\"bad\">"), std::string::npos);
    // Its profile enters no figure: the group columns of fig. 7's data are all NaN.
    std::stringstream dat(slurp(fx.partial / "figures" / "fig7_existence_pdf.dat"));
    std::string line;
    int rows = 0;
    while (std::getline(dat, line)) {
        if (line.empty()) break;  // the end of index 0
        if (line[0] == '#') continue;
        std::stringstream ls(line);
        std::string y, ps, ses, pg, seg;
        ls >> y >> ps >> ses >> pg >> seg;
        EXPECT_EQ(pg, "NaN") << line;
        EXPECT_NE(ps, "NaN") << line;
        ++rows;
    }
    EXPECT_GT(rows, 10);
    // Nor any finding, and the checks fail.
    const auto s = nlohmann::json::parse(slurp(fx.partial / "summary.json"));
    EXPECT_EQ(s["unusable_runs"].size(), 1u);
    EXPECT_EQ(s["findings_reproduced"].get<int>(), 0);
    for (const auto& f : s["findings"]) EXPECT_EQ(f["verdict"], "Not tested");
    bool run_failed = false;
    for (const auto& c : s["failed"]) run_failed = run_failed || c["check"] == "run completed";
    EXPECT_TRUE(run_failed);
    // The complete report has none of this.
    const std::string ok = slurp(fx.full / "index.html");
    EXPECT_EQ(ok.find("banner bad"), std::string::npos);
}

TEST(ReportHtml, AbsentOptionalInputsSaySo) {
    NEED_FIXTURE();
    const std::string html = slurp(fx.full / "index.html");
    for (const char* opt : {"--sweep DIR", "--study DIR", "--bench JSON", "--checks JSON"})
        EXPECT_NE(html.find(std::string("(<code>") + opt), std::string::npos) << opt;
    const std::string partial = slurp(fx.partial / "index.html");
    EXPECT_NE(partial.find("No media given"), std::string::npos);
}

TEST(ReportHtml, OptionalInputsAppearWhenGiven) {
    NEED_FIXTURE();
    const std::string html = slurp(fx.extras / "index.html");
    for (const char* fig :
         {"sensitivity_existence_pdf", "sensitivity_velocity", "accuracy_vs_cost", "cost_vs_n"})
        EXPECT_TRUE(fs::exists(fx.extras / "figures" / (std::string(fig) + ".svg"))) << fig;
    EXPECT_NE(html.find("stiff drag"), std::string::npos);
    EXPECT_NE(html.find("the paper's setting"), std::string::npos);
    EXPECT_NE(html.find("ratio to Step/bare_kernel"), std::string::npos);
    EXPECT_NE(html.find("+15.00 ns"), std::string::npos) << "drag's cost from the on/off pair";
    EXPECT_NE(html.find("The performance targets as measured ratios"), std::string::npos);
    EXPECT_NE(html.find("skipped: too slow here"), std::string::npos);
    const auto s = nlohmann::json::parse(slurp(fx.extras / "summary.json"));
    ASSERT_EQ(s["checks_failed"].get<int>(), 1);
    EXPECT_EQ(s["failed"][0]["case"], "stiff drag");
    EXPECT_EQ(slurp(fx.extras / "failed-checks.txt").find("hard cases | stiff drag"), 0u);
    // --strict turns a failed check into a non-zero exit, with the report still written.
    const fs::path out = scratch_dir("strict") / "r";
    const Result r = sh("'" + kBin + "' report --single '" + fx.single.string() + "' --group '" +
                            fx.group.string() + "' --checks '" + fx.checks.string() +
                            "' --no-pdf --rerun-limit 0 --strict -o '" + out.string() + "'",
                        out.parent_path());
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("1 of"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(out / "index.html"));
}

// The report's readers have the page and docs/, not the project's working spec or its issues:
// the page states each assumption instead of citing a section.
TEST(ReportHtml, CitesNoSpecSectionOrIssue) {
    NEED_FIXTURE();
    const std::regex citation(R"re(\b(spec|issue) [0-9]|\(spec\)|the issue\b)re",
                              std::regex::icase);
    for (const auto& dir : {fx.full, fx.extras, fx.partial}) {
        const std::string html = slurp(dir / "index.html");
        std::smatch m;
        EXPECT_FALSE(std::regex_search(html, m, citation))
            << dir << ": " << html.substr(std::max<std::ptrdiff_t>(0, m.position() - 80), 160);
    }
}

TEST(ReportHtml, DeterminismCheckReRunsTheScene) {
    NEED_FIXTURE();
    const std::string html = slurp(fx.full / "index.html");
    // Both runs were written by this binary, so both are re-run and compared.
    const std::regex re(
        "determinism: re-run of the stored scene[^<]*</td><td>identical \\((\\d+) datasets");
    int found = 0;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), re); it != std::sregex_iterator();
         ++it) {
        ++found;
        EXPECT_GT(std::stoi((*it)[1]), 10);
    }
    EXPECT_EQ(found, 2);
}

struct BadInput {
    const char* name;
    std::string args;   // after `report`
    const char* error;  // a piece of the one-line message
};

class ReportBadInput : public ::testing::TestWithParam<int> {};

TEST_P(ReportBadInput, OneLineErrorAndNoReport) {
    NEED_FIXTURE();
    const fs::path s = scratch_dir("bad" + std::to_string(GetParam()));
    fs::create_directories(s / "empty");
    fs::create_directories(s / "nomovie");
    fs::copy_file(fx.media / "strip.png", s / "nomovie" / "strip.png");
    fs::copy_file(fx.media / "poster.png", s / "nomovie" / "poster.png");
    std::ofstream(s / "broken.json") << "[{\"case\": \"x\",";
    std::ofstream(s / "notbench.json") << "{\"results\": []}";
    fs::create_directories(s / "study");
    fs::copy_file(fx.study / "accuracy.json", s / "study" / "accuracy.json");
    std::ofstream(s / "study" / "accuracy.csv") << "integrator,dt\nrk4,0.002\n";
    fs::create_directories(s / "sweep");
    fs::copy_file(fx.sweep / "bed.e@0.65.h5", s / "sweep" / "bed.e@0.65.h5");
    std::ofstream(s / "sweep" / "sweep.json")
        << R"({"runs": [{"file": "bed.e@0.65.h5", "key": "bed.e", "value": 0.7}]})";
    const std::string S = " --single '" + fx.single.string() + "'",
                      G = " --group '" + fx.group.string() + "'";
    const std::vector<BadInput> cases = {
        {"missing run", " --single '" + (s / "nope.h5").string() + "'" + G, "no such file"},
        {"not a run file", " --single '" + (s / "broken.json").string() + "'" + G,
         "not an HDF5 file"},
        {"group run as single", " --single '" + fx.group.string() + "'" + G, "group-mode run"},
        {"missing media dir", S + G + " --media '" + (s / "nomedia").string() + "'",
         "no such directory"},
        {"media without movie", S + G + " --media '" + (s / "nomovie").string() + "'",
         "movie.mp4 is missing"},
        {"broken checks", S + G + " --checks '" + (s / "broken.json").string() + "'",
         "invalid JSON"},
        {"not benchmark JSON", S + G + " --bench '" + (s / "notbench.json").string() + "'",
         "not Google Benchmark JSON"},
        {"study csv mismatch", S + G + " --study '" + (s / "study").string() + "'",
         "accuracy.csv has 1 rows"},
        {"sweep without sweep.json", S + G + " --sweep '" + (s / "empty").string() + "'",
         "sweep.json is missing"},
        {"sweep value disagrees", S + G + " --sweep '" + (s / "sweep").string() + "'",
         "ran with bed.e = 0.65, not 0.7"},
    };
    ASSERT_LT(std::size_t(GetParam()), cases.size());
    const BadInput& c = cases[std::size_t(GetParam())];
    const fs::path out = s / "out";
    const Result r =
        sh("'" + kBin + "' report" + c.args + " --no-pdf -o '" + out.string() + "'", s);
    EXPECT_NE(r.code, 0) << c.name;
    const auto l = lines(r.err);
    ASSERT_EQ(l.size(), 1u) << c.name << ": " << r.err;
    EXPECT_EQ(l[0].rfind("bedload: ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find(c.error), std::string::npos) << c.name << ": " << l[0];
    EXPECT_FALSE(fs::exists(out / "index.html")) << c.name;
}
INSTANTIATE_TEST_SUITE_P(Cases, ReportBadInput, ::testing::Range(0, 10));

// ---- The findings' tests on synthetic profiles with known answers.

namespace {

// A profile with K blocks: value(y) + noise that differs per block (deterministic).
Profile synthetic(const std::function<double(double)>& pdf, const std::function<double(double)>& u,
                  double noise, int blocks = 8) {
    Profile p;
    const double w = 0.25;
    for (int i = 0; i < 40; ++i) p.y.push_back((i + 0.5) * w);
    double total = 0;
    for (double y : p.y) total += pdf(y) * w;
    for (int k = 0; k < blocks; ++k) {
        std::vector<double> bp, bu;
        for (std::size_t i = 0; i < p.y.size(); ++i) {
            const double e = noise * std::sin(1.7 * double(k + 1) * double(i + 3));
            bp.push_back(std::max(0.0, pdf(p.y[i]) / total * (1 + e)));
            bu.push_back(u(p.y[i]) * (1 + 0.1 * e));
        }
        p.block_pdf.push_back(bp);
        p.block_u.push_back(bu);
    }
    const std::size_t n = p.y.size();
    p.pdf.assign(n, 0);
    p.u.assign(n, 0);
    p.pdf_se.assign(n, 0);
    p.u_se.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < blocks; ++k) {
            p.pdf[i] += p.block_pdf[std::size_t(k)][i] / blocks;
            p.u[i] += p.block_u[std::size_t(k)][i] / blocks;
        }
    }
    return p;
}

std::map<std::string, Finding> by_id(const std::vector<Finding>& v) {
    std::map<std::string, Finding> m;
    for (const auto& f : v) m[f.id] = f;
    return m;
}

}  // namespace

TEST(Findings, KnownDifferencesAreFoundAndTheirOppositesAreNot) {
    auto line = [](double slope) { return [slope](double y) { return 6.0 + slope * y; }; };
    // Group: more weight near the bed, less in the middle, a tail above the single's reach,
    // slower and with a gentler slope.
    const Profile single = synthetic(
        [](double y) { return y < 0.5 || y > 6.0 ? 0.0 : std::exp(-(y - 3.0) * (y - 3.0) / 4.0); },
        line(0.6), 0.02);
    const Profile group = synthetic(
        [](double y) {
            if (y < 0.5 || y > 7.5) return 0.0;
            return std::exp(-(y - 3.0) * (y - 3.0) / 4.0) * (y < 2   ? 1.4
                                                             : y < 5 ? 0.8
                                                                     : 1.0) +
                   (y > 6 ? 0.05 : 0.0);
        },
        line(0.4), 0.02);
    FindingInputs in;
    in.single = &single;
    in.group = &group;
    auto f = by_id(evaluate_findings(in));
    EXPECT_EQ(f["near-bed"].verdict, Verdict::reproduced) << f["near-bed"].reason;
    EXPECT_EQ(f["mid-layer"].verdict, Verdict::reproduced) << f["mid-layer"].reason;
    EXPECT_EQ(f["above-max"].verdict, Verdict::reproduced) << f["above-max"].reason;
    EXPECT_EQ(f["slower"].verdict, Verdict::reproduced) << f["slower"].reason;
    EXPECT_EQ(f["gentler"].verdict, Verdict::reproduced) << f["gentler"].reason;
    EXPECT_EQ(f["inflection"].verdict, Verdict::not_reproduced)
        << "straight lines have no inflection";
    // Swapped, every difference has the opposite sign: nothing is reproduced.
    FindingInputs swapped;
    swapped.single = &group;
    swapped.group = &single;
    for (const auto& g : evaluate_findings(swapped)) {
        EXPECT_NE(g.verdict, Verdict::reproduced) << g.id << ": " << g.reason;
        EXPECT_EQ(g.verdict == Verdict::untestable, false) << g.id;
    }
    // Identical profiles: within the noise.
    FindingInputs same;
    same.single = &single;
    same.group = &single;
    auto s = by_id(evaluate_findings(same));
    EXPECT_EQ(s["near-bed"].verdict, Verdict::not_reproduced);
    EXPECT_NE(s["near-bed"].reason.find("within the noise"), std::string::npos)
        << s["near-bed"].reason;
}

TEST(Findings, InflectionNearFiveIsFoundOnlyWhenItIsThere) {
    auto flat_pdf = [](double y) { return y < 0.5 || y > 8.0 ? 0.0 : 1.0; };
    auto hinge = [](double yb) {
        return [yb](double y) { return 6.0 + 0.8 * y - 0.6 * std::max(0.0, y - yb); };
    };
    const Profile single = synthetic(
        flat_pdf, [](double y) { return 6.0 + 0.5 * y; }, 0.01);
    const Profile at5 = synthetic(flat_pdf, hinge(5.0), 0.01);
    const Profile at3 = synthetic(flat_pdf, hinge(3.0), 0.01);
    FindingInputs in;
    in.single = &single;
    in.group = &at5;
    auto f = by_id(evaluate_findings(in));
    EXPECT_EQ(f["inflection"].verdict, Verdict::reproduced) << f["inflection"].reason;
    const InflectionFit fit = fit_inflection(at5);
    EXPECT_NEAR(fit.break_y, 5.0, 0.26);
    EXPECT_NEAR(fit.change.value, -0.6, 0.05);
    in.group = &at3;
    f = by_id(evaluate_findings(in));
    EXPECT_EQ(f["inflection"].verdict, Verdict::not_reproduced);
    EXPECT_NE(f["inflection"].reason.find("outside"), std::string::npos) << f["inflection"].reason;
}

TEST(Findings, MissingRunMakesEveryFindingUntestable) {
    const Profile p = synthetic([](double) { return 1.0; }, [](double y) { return y; }, 0.01);
    FindingInputs in;
    in.single = &p;
    in.group_problem = "the group run is incomplete";
    for (const auto& f : evaluate_findings(in)) {
        EXPECT_EQ(f.verdict, Verdict::untestable);
        EXPECT_NE(f.reason.find("incomplete"), std::string::npos);
    }
}

TEST(Analysis, BlockErrorIsTheSpreadOfBlockValuesOverRootK) {
    Profile p;
    p.y = {0.125, 0.375};
    p.pdf = {1.0, 3.0};
    p.pdf_se = {100.0, 100.0};  // ignored when blocks exist
    p.block_pdf = {{0.0, 2.0}, {2.0, 4.0}, {1.0, 3.0}};
    p.u = p.pdf;
    p.u_se = p.pdf_se;
    p.block_u = p.block_pdf;
    const Estimate e = linear_pdf(p, {1.0, 1.0});
    EXPECT_DOUBLE_EQ(e.value, 4.0);
    // Block sums 2, 6, 4: sd 2, over sqrt(3).
    EXPECT_NEAR(e.se, 2.0 / std::sqrt(3.0), 1e-12);
    // Without blocks the bins' errors add in quadrature.
    p.block_pdf.clear();
    EXPECT_NEAR(linear_pdf(p, {1.0, 1.0}).se, std::sqrt(2.0) * 100.0, 1e-9);
}

TEST(Analysis, HistogramIsANormalisedDensity) {
    const std::vector<double> v = {0.5, 1.5, 1.5, 2.5};
    const auto h = histogram(v, {0.0, 1.0, 2.0, 3.0});
    ASSERT_EQ(h.density.size(), 3u);
    EXPECT_DOUBLE_EQ(h.density[1], 0.5);
    double area = 0;
    for (double d : h.density) area += d;
    EXPECT_DOUBLE_EQ(area, 1.0);
    const Distribution d = describe({3.0, 1.0, 2.0, kNaN});
    EXPECT_EQ(d.n, 3u);
    EXPECT_DOUBLE_EQ(d.median, 2.0);
    EXPECT_DOUBLE_EQ(d.max, 3.0);
}

TEST(Analysis, FernandezLuqueVanBeek) {
    // u*c for tau*c = 0.05, s = 2.6, d = 4 mm: sqrt(0.05 * 1.6 * 9.81 * 0.004).
    const double usc = critical_u_star(0.05, 2.6, 0.004);
    EXPECT_NEAR(usc, std::sqrt(0.05 * 1.6 * 9.81 * 0.004), 1e-15);
    EXPECT_NEAR(fernandez_luque_van_beek(0.116, usc), 11.5 * (0.116 - 0.7 * usc), 1e-15);
}

TEST(Util, Sha256MatchesTheStandardVectors) {
    EXPECT_EQ(sha256_hex("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

namespace {

// A synthetic `make bench` output (Google Benchmark's JSON, names as bench/bench_step.cpp
// writes them): the targets table's ratios, verdicts and missing-benchmark notes.
const char* kSyntheticBench = R"({
  "context": {"date": "2024-01-01T00:00:00", "host_name": "ci", "num_cpus": 2,
              "cpu_model": "Test CPU", "cores": "2", "dt_s": "0.002", "bedload_arch": "native"},
  "benchmarks": [
    {"name": "Kernel/bare_rk4/100000/real_time", "run_type": "iteration", "iterations": 100,
     "real_time": 0.7246, "cpu_time": 0.72, "time_unit": "ms", "items_per_second": 1.38e8,
     "N": 100000, "threads": 1},
    {"name": "Kernel/bare_rk4/10000/real_time", "run_type": "iteration", "iterations": 100,
     "real_time": 71.0, "cpu_time": 71.0, "time_unit": "us", "items_per_second": 1.40e8},
    {"name": "Step/full_physics/10000/real_time", "run_type": "iteration", "iterations": 10,
     "real_time": 0.1667, "time_unit": "ms", "items_per_second": 6.0e7, "allocations_per_step": 0},
    {"name": "Step/full_physics/100000/real_time", "run_type": "iteration", "iterations": 10,
     "real_time": 1.818, "time_unit": "ms", "items_per_second": 5.5e7, "allocations_per_step": 0,
     "collisions_per_step": 250},
    {"name": "Step/full_physics/1000000/real_time", "run_type": "iteration", "iterations": 10,
     "real_time": 25.0, "time_unit": "ms", "items_per_second": 4.0e7, "allocations_per_step": 0.5},
    {"name": "Step/full_physics_threads/100000/threads:1/real_time", "run_type": "iteration",
     "real_time": 1.818, "time_unit": "ms", "items_per_second": 5.5e7, "threads": 1},
    {"name": "Step/full_physics_threads/100000/threads:2/real_time", "run_type": "iteration",
     "real_time": 1.0, "time_unit": "ms", "items_per_second": 1.0e8, "threads": 1},
    {"name": "Step/full_physics_threads/1000000/threads:1/real_time", "run_type": "iteration",
     "real_time": 25.0, "time_unit": "ms", "items_per_second": 4.0e7},
    {"name": "Step/full_physics_threads/1000000/threads:2/real_time", "run_type": "iteration",
     "real_time": 16.7, "time_unit": "ms", "items_per_second": 6.0e7},
    {"name": "Step/all_pairs/10000/real_time", "run_type": "iteration", "real_time": 10.0,
     "time_unit": "ms", "items_per_second": 1.0e6},
    {"name": "Step/all_pairs/1000/real_time", "run_type": "iteration", "real_time": 0.1,
     "time_unit": "ms", "items_per_second": 1.0e7},
    {"name": "Step/full_physics/1000/real_time", "run_type": "iteration", "real_time": 0.02,
     "time_unit": "ms", "items_per_second": 5.0e7},
    {"name": "Step/dense/100000/real_time", "run_type": "iteration", "real_time": 4.0,
     "time_unit": "ms", "items_per_second": 2.5e7, "collisions_per_step": 5000},
    {"name": "Step/full_physics_shuffled/100000/real_time", "run_type": "iteration",
     "real_time": 2.0, "time_unit": "ms", "items_per_second": 5.0e7},
    {"name": "Step/full_physics_shuffled/1000000/real_time", "run_type": "iteration",
     "error_occurred": true, "error_message": "the first step took 1.4 s"},
    {"name": "Memory/full_physics/1000000/real_time", "run_type": "iteration", "real_time": 30,
     "time_unit": "ms", "items_per_second": 3.3e7, "bytes_per_particle": 150.0,
     "heap_bytes_per_particle": 140.0},
    {"name": "Output/trajectory_double/100000/real_time", "run_type": "iteration",
     "real_time": 40, "time_unit": "ms", "items_per_second": 2.5e7, "s_per_frame": 0.004,
     "bytes_per_frame": 2.0e6, "raw_bytes_per_frame": 3.2e6, "output_stride_steps": 5},
    {"name": "Ratios/interleaved/100000/iterations:20/real_time", "run_type": "iteration",
     "real_time": 90, "time_unit": "ms", "N": 100000, "bare_per_s": 1.2e8,
     "one_thread_per_s": 3.0e7, "two_threads_per_s": 5.4e7, "one_thread_to_bare": 0.25,
     "two_threads_to_one": 1.8, "bare_two_threads_per_s": 2.3e8, "bare_two_threads_to_one": 1.92},
    {"name": "Ratios/scaling_1e6_to_1e4/iterations:6/real_time", "run_type": "iteration",
     "real_time": 350, "time_unit": "ms", "N": 1000000, "small_per_s": 3.6e7,
     "large_per_s": 2.4e7, "cost_ratio": 1.5},
    {"name": "Ratios/storage_sort/1000000/iterations:2/real_time", "run_type": "iteration",
     "real_time": 9000, "time_unit": "ms", "N": 1000000, "sorted_per_s": 1.5e7,
     "unsorted_per_s": 1.0e7, "sorted_to_unsorted": 1.5},
    {"name": "GroupRun_table1/timing:0/real_time", "run_type": "iteration", "real_time": 800,
     "time_unit": "ms", "N": 8}
  ]})";

// ctest runs each test in its own process, in parallel: each gets its own directory.
struct SyntheticBench {
    fs::path dir = scratch_dir(std::string("bench-") +
                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    Bench bench;
    SyntheticBench() {
        std::ofstream(dir / "bench.json") << kSyntheticBench;
        bench = load_bench((dir / "bench.json").string());
    }
};

const BenchTarget& target_named(const std::vector<BenchTarget>& v, const std::string& part) {
    for (const auto& t : v)
        if (t.quantity.find(part) != std::string::npos) return t;
    throw std::runtime_error("no target row containing " + part);
}

}  // namespace

TEST(BenchTargets, NamesCountersThreadsAndSkipsAreRead) {
    const SyntheticBench s;
    const Bench& b = s.bench;
    EXPECT_EQ(b.context.at("cpu_model"), "Test CPU");
    ASSERT_EQ(b.skipped.size(), 1u);
    EXPECT_EQ(b.skipped[0].first, "Step/full_physics_shuffled/1000000/real_time");
    const BenchRow* two = b.find("Step/full_physics_threads", 100000, 2);
    ASSERT_NE(two, nullptr) << "threads:2 in the name is the thread count";
    EXPECT_EQ(two->family, "Step/full_physics_threads (2 threads)");
    const BenchRow* mem = b.find("Memory/full_physics", 1000000);
    ASSERT_NE(mem, nullptr);
    EXPECT_DOUBLE_EQ(mem->counter("bytes_per_particle"), 150.0);
    EXPECT_TRUE(std::isnan(mem->counter("iterations")));
    EXPECT_EQ(bare_family(b), "Kernel/bare_rk4");
    ASSERT_NE(bare_reference(b), nullptr);
    EXPECT_EQ(bare_reference(b)->n, 100000);
}

TEST(BenchTargets, RatiosAgainstTheirTargets) {
    const SyntheticBench s;
    const auto t = bench_targets(s.bench);
    const auto& bare = target_named(t, "against the bare");
    EXPECT_NEAR(bare.value, 5.5e7 / 1.38e8, 1e-12);
    EXPECT_EQ(bare.pass, std::optional<bool>(true));  // 0.399 >= 0.36
    const auto& lammps = target_named(t, "LAMMPS");
    EXPECT_NEAR(lammps.value, 5.5e7 / 16.6e6, 1e-12);
    EXPECT_EQ(lammps.pass, std::optional<bool>(true));  // 55 M/s >= 50 M/s
    const auto& scale = target_named(t, "against N = 10<sup>4</sup>");
    EXPECT_NEAR(scale.value, 6.0e7 / 4.0e7, 1e-12);     // cost ratio = inverse rate ratio
    EXPECT_EQ(scale.pass, std::optional<bool>(false));  // 1.5 > 1.3
    const auto& th5 = target_named(t, "threads against one, N = 10<sup>5</sup>");
    EXPECT_NEAR(th5.value, 1.0e8 / 5.5e7, 1e-12);
    EXPECT_EQ(th5.pass, std::optional<bool>(true));  // 1.82 >= 1.7
    const auto& th6 = target_named(t, "threads against one, N = 10<sup>6</sup>");
    EXPECT_EQ(th6.pass, std::optional<bool>(false));  // 1.5 < 1.7
    // Ratios a benchmark measured itself, interleaved; a missing N says why.
    const auto& bare_i = target_named(t, "against the bare kernel, interleaved");
    EXPECT_DOUBLE_EQ(bare_i.value, 0.25);
    EXPECT_EQ(bare_i.pass, std::optional<bool>(false));  // 0.25 < 0.36
    EXPECT_NE(bare_i.measured.find("30 M/s ÷ 120 M/s"), std::string::npos) << bare_i.measured;
    const auto& th5_i = target_named(t, "N = 10<sup>5</sup>, interleaved");
    EXPECT_DOUBLE_EQ(th5_i.value, 1.8);
    EXPECT_EQ(th5_i.pass, std::optional<bool>(true));
    EXPECT_NE(th5_i.note.find("ran 1.92 times as fast on two"), std::string::npos) << th5_i.note;
    const auto& th6_i = target_named(t, "N = 10<sup>6</sup>, interleaved");
    EXPECT_EQ(th6_i.measured, "not measured");
    EXPECT_FALSE(th6_i.pass.has_value());
    const auto& scale_i = target_named(t, "the two interleaved");
    EXPECT_DOUBLE_EQ(scale_i.value, 1.5);
    EXPECT_EQ(scale_i.pass, std::optional<bool>(false));  // 1.5 > 1.3
    EXPECT_NE(scale_i.measured.find("36 M/s ÷ 24 M/s"), std::string::npos) << scale_i.measured;
    const auto& ap = target_named(t, "All-pairs");
    EXPECT_NEAR(ap.value, 6.0e7 / 1.0e6, 1e-9);
    EXPECT_FALSE(ap.pass.has_value()) << "the issue sets no target for all pairs";
    EXPECT_NE(ap.note.find("N = 10<sup>3</sup>: 5"), std::string::npos) << ap.note;
    const auto& mem = target_named(t, "Memory per particle");
    EXPECT_DOUBLE_EQ(mem.value, 150.0);
    EXPECT_EQ(mem.pass, std::optional<bool>(true));
    const auto& alloc = target_named(t, "Allocations");
    EXPECT_DOUBLE_EQ(alloc.value, 0.5);
    EXPECT_NE(alloc.compared.find("Step/full_physics/1000000"), std::string::npos);
    EXPECT_EQ(alloc.pass, std::optional<bool>(false));
    const auto& group = target_named(t, "table-1 group run");
    EXPECT_DOUBLE_EQ(group.value, 0.8);
    EXPECT_EQ(group.pass, std::optional<bool>(true));
    const auto& shuffled6 = target_named(t,
                                         "Unsorted start (index order unrelated to x order) "
                                         "against a sorted one, N = 10<sup>6</sup>");
    EXPECT_EQ(shuffled6.measured, "not measured");
    EXPECT_NE(shuffled6.note.find("skipped: the first step took 1.4 s"), std::string::npos);
    const auto& sort6 = target_named(t,
                                     "Storage sorted into x order every few steps against "
                                     "never, from a shuffled start, N = 10<sup>6</sup>");
    EXPECT_DOUBLE_EQ(sort6.value, 1.5);
    EXPECT_FALSE(sort6.pass.has_value()) << "measured, with no target of its own";
    EXPECT_NE(sort6.measured.find("15 M/s ÷ 10 M/s"), std::string::npos) << sort6.measured;
    EXPECT_EQ(target_named(t, "from a shuffled start, N = 10<sup>5</sup>").measured,
              "not measured");
    const auto& out = target_named(t, "Trajectory output (double)");
    EXPECT_NEAR(out.value, 0.004 / 1.818e-3, 1e-9);
    EXPECT_NE(out.note.find("2 MB per frame"), std::string::npos) << out.note;
    EXPECT_EQ(target_named(t, "Trajectory output (float32)").measured, "not measured");
}

TEST(BenchTargets, CostFigureHasAFamilyPerLineAndTheBareKernelAsReference) {
    const SyntheticBench s;
    Figure f = plot_cost_vs_n(s.bench);
    for (const char* block :
         {": Step/full_physics: N", ": Step/full_physics_threads (2 threads): N",
          ": Step/all_pairs: N", "horizontal reference"})
        EXPECT_NE(f.data.find(block), std::string::npos) << block << "\n" << f.data;
    for (const char* absent : {"Memory/", "Output/", "GroupRun", "Ratios/", ": Step/dense"})
        EXPECT_EQ(f.data.find(absent), std::string::npos)
            << absent << " is not a line (one point, or not particle-steps)";
    EXPECT_NE(f.body.find("bare RK4 kernel at N = 100000"), std::string::npos) << f.body;
    EXPECT_NE(f.body.find("set logscale xy"), std::string::npos);
    // gnuplot draws it.
    FigureSet set(s.dir / "figures");
    set.add(std::move(f));
    set.render(1, "test");
    for (const char* ext : {".gp", ".dat", ".svg", ".pdf", ".png"})
        EXPECT_TRUE(fs::exists(s.dir / "figures" / (std::string("cost_vs_n") + ext))) << ext;
}
