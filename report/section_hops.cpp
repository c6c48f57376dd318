#include <fmt/format.h>

#include "report/sections.hpp"

namespace bedload::report {

void hops_section(const ReportContext& c, Page& page) {
    const RunData& single = c.single;
    const RunData& group = c.group;
    page.section("hops", "Hop statistics");
    struct HopQuantity {
        const char* name;
        std::vector<double> RunData::*m;
        int dec;
    };
    const HopQuantity quantities[] = {{"hop height h/d", &RunData::hop_height, 2},
                                      {"hop length l/d", &RunData::hop_length, 1},
                                      {"hop duration [s]", &RunData::hop_duration, 3},
                                      {"hops per sequence", &RunData::hops_per_sequence, 1}};
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> cls;
    for (const RunData* r : {&single, &group}) {
        for (const HopQuantity& q : quantities) {
            if (!r->usable()) continue;
            const Distribution d = describe(r->*q.m);
            rows.push_back({esc(r->role), q.name, fmt::format("{}", d.n), fixed(d.mean, q.dec),
                            fixed(d.sd, q.dec), fixed(d.p10, q.dec), fixed(d.median, q.dec),
                            fixed(d.p90, q.dec), fixed(d.max, q.dec)});
            cls.push_back("");
        }
        if (!r->usable()) {
            rows.push_back(
                {esc(r->role), "<b>left out</b>", "—", "—", "—", "—", "—", "—", esc(r->problem())});
            cls.push_back("bad");
        }
    }
    page.table({"run", "quantity", "n", "mean", "sd", "10 %", "median", "90 %", "max"}, rows,
               "Hop statistics. A hop runs from one bed contact (or pick-up) to the next; its "
               "height is the peak "
               "of the particle's bottom above the crests, its length the streamwise distance.",
               {false, false, true, true, true, true, true, true, true}, cls);
    page.figure("fig-hops", c.svg("hops_histograms"),
                "Distributions of hop height, length and duration, and of the number of hops "
                "between a pick-up "
                "and a stop, for both runs (densities)." +
                    c.unusable_note() + figure_files("hops_histograms"));
}

}  // namespace bedload::report
