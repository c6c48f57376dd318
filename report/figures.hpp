// Figures drawn by gnuplot. Each figure is written under DIR/figures/ as NAME.dat (its
// data, columns named in the header), NAME.gp (a script a user can restyle and re-run),
// and the script's outputs NAME.svg, NAME.pdf and NAME.png.
#pragma once
#include <string>
#include <vector>

#include "report/util.hpp"

namespace bedload::report {

struct Figure {
    std::string name;               // file stem
    std::string title;              // one line, for the script's header
    int width = 640, height = 440;  // SVG size (px at 96 dpi); PDF and PNG keep the proportions
    std::string data;               // NAME.dat
    std::string body;  // gnuplot commands after the terminal is set; the data file is DATA
    std::vector<std::string> sources;  // the inputs it was computed from
};

// The style every figure shares (colours, fonts, tics), placed at the top of each script.
std::string gnuplot_style();

class FigureSet {
  public:
    explicit FigureSet(fs::path dir) : dir_(std::move(dir)) {}
    void add(Figure f) { figures_.push_back(std::move(f)); }
    // Writes every .dat and .gp, then runs gnuplot on them, `jobs` at a time.
    // Throws InputError naming the figure and its log when gnuplot fails.
    void render(int jobs, const std::string& version);
    // The SVG, ready to inline: ids prefixed with the figure's name.
    std::string svg(const std::string& name) const;
    const fs::path& dir() const { return dir_; }
    const std::vector<Figure>& figures() const { return figures_; }

  private:
    fs::path dir_;
    std::vector<Figure> figures_;
};

// A gnuplot string literal.
std::string gp_quote(const std::string& s);

}  // namespace bedload::report
