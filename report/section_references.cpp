#include "report/sections.hpp"

namespace bedload::report {

void references_section(const ReportContext& /*c*/, Page& page) {
    page.section("references", "References");
    page.html(
        "<ol class=\"refs\">"
        "<li>Gotoh, H., Tsujimoto, T. &amp; Nakagawa, H. Numerical analysis of the dynamics of "
        "bed-load particles "
        "as granular material. Proc. Japan Society of Civil "
        "Engineers (JSCE), early 1990s.</li>"
        "<li>Meyer-Peter, E. &amp; Müller, R. (1948). Formulas for bed-load transport. Proc. 2nd "
        "Meeting of the "
        "International Association for Hydraulic Structures Research (IAHR), Stockholm, 39–64.</li>"
        "<li>Fernandez Luque, R. &amp; van Beek, R. (1976). Erosion and transport of bed-load "
        "sediment. Journal of "
        "Hydraulic Research 14(2), 127–144.</li>"
        "<li>Tsujimoto, T. &amp; Nakagawa, H. The irregular successive saltation model, ref. 1 of "
        "the paper: the "
        "source of its single-particle model and stop criterion.</li>"
        "<li>Campbell, C. S. &amp; Brennen, C. E. (1985). Computer simulation of granular shear "
        "flows. Journal of "
        "Fluid Mechanics 151, 167–188.</li>"
        "</ol>\n");
}

}  // namespace bedload::report
