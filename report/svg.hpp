// Inlining gnuplot SVGs in one HTML page: gnuplot reuses fixed ids (gnuplot_canvas,
// gpPt0, ...) in every file, so each inlined copy gets its ids prefixed.
#pragma once
#include <string>
#include <vector>

namespace bedload::report {

// Drops the XML prolog and DOCTYPE, prefixes every id and every reference to it
// (href="#id", xlink:href='#id', url(#id)), and drops the fixed width/height so CSS sizes it.
std::string inline_svg(const std::string& svg, const std::string& prefix);

// Every id="..." / id='...' in a document, in order (for tests and self-checks).
std::vector<std::string> svg_ids(const std::string& text);
// Every local reference (#name) from href, xlink:href and url().
std::vector<std::string> svg_references(const std::string& text);

}  // namespace bedload::report
