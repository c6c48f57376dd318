#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

namespace {

// The snapshot strip and the movie (with its poster frame for print).
void media_figures(const Media& media, Page& page) {
    const std::string cap = fmt::format(
        "The snapshot strip (cf. the paper's fig. 6): consecutive frames of the converged group, "
        "particles numbered, collisions marked where they happen. The bed is drawn schematically: "
        "the model's bed is statistical (each landing meets a fresh patch of grains). "
        "Rendered by <code>bedload render</code>; files from <code>{}</code>.",
        esc(media.dir.string()));
    page.figure("fig-strip", "<img class=\"strip\" src=\"media/strip.png\" alt=\"snapshot strip\">",
                cap, "media");
    page.figure(
        "fig-movie",
        "<video controls preload=\"metadata\" poster=\"media/poster.png\" src=\"media/movie.mp4\" "
        "width=\"100%\"></video>"
        "<img class=\"print-only\" src=\"media/poster.png\" alt=\"movie poster frame\">",
        "The movie of the group run (<a href=\"media/movie.mp4\">media/movie.mp4</a>, H.264); in "
        "print, its "
        "poster frame.",
        "media");
}

}  // namespace

void paper_figures_section(const ReportContext& c, Page& page) {
    page.section("figures", "The paper's figures");
    page.subsection("Fig. 6: the particle group in motion");
    if (c.media) {
        media_figures(*c.media, page);
    } else {
        page.html(
            "<p class=\"absent\">No media given (<code>--media DIR</code> with strip.png, "
            "movie.mp4 and "
            "poster.png, written by <code>bedload render</code>): the snapshot strip and the movie "
            "are not part "
            "of this report.</p>\n");
    }
    const std::string band = fmt::format(
        "Bands: ±{:g} block standard errors (the spread between the statistics "
        "blocks of each run, over √K).",
        kSigmas);
    page.subsection("Fig. 7: existence probability density");
    const std::string fig7 = page.figure(
        "fig-existence", c.svg("fig7_existence_pdf"),
        fmt::format(
            "Existence probability density of the particle centre, p(y/d), for the group run with "
            "collisions and the single-particle run (cf. the paper's fig. 7). {} Dotted lines: the "
            "layers of "
            "the findings' tests (near-bed below y/d = {:g}, middle to {:g}).{}{}",
            band, kNearBedTop, kMiddleTop, c.unusable_note(), figure_files("fig7_existence_pdf")),
        "plot half");
    page.subsection("Fig. 8: mean particle velocity");
    const std::string fig8 =
        page.figure("fig-velocity", c.svg("fig8_velocity"),
                    fmt::format("Mean streamwise particle velocity u/u* per height bin, both runs "
                                "(cf. the paper's fig. 8), "
                                "with the log-law fluid velocity the particles feel. {} Dashed: "
                                "the group's two-segment fit "
                                "used by the inflection test.{}{}",
                                band, c.unusable_note(), figure_files("fig8_velocity")),
                    "plot half");
    page.para(fmt::format(
        "The paper's experimental points in figs. 7–8 are not in its text, so none are drawn. "
        "{} and {} compare the two simulations, as the paper does; § findings states whether each "
        "of its observations appears here.",
        fig7, fig8));
}

}  // namespace bedload::report
