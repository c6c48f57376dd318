// What the report's figure writers share: the data file they write, the names of the two
// runs' lines, and the pieces of a gnuplot script (report/plots.cpp, report/plots_inputs.cpp).
#pragma once
#include <fmt/format.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "report/figures.hpp"
#include "report/run_data.hpp"

namespace bedload::report {

// A gnuplot data file of indexed blocks (separated by two blank lines), headed by its figure's
// title.
class DataFile {
  public:
    explicit DataFile(const std::string& title) { comment(title); }
    void comment(const std::string& c) { text_ += "# " + c + "\n"; }
    int block(const std::string& what) {
        if (blocks_ > 0) text_ += "\n\n";
        text_ += fmt::format("# index {}: {}\n", blocks_, what);
        return blocks_++;
    }
    void row(std::initializer_list<double> v) {
        bool first = true;
        for (double x : v) {
            if (!first) text_ += ' ';
            text_ += dat(x);
            first = false;
        }
        text_ += "\n";
    }
    void row_text(const std::string& s) { text_ += s + "\n"; }
    void gap() { text_ += "\n"; }  // a break inside a block: a new polygon or line segment
    const std::string& text() const { return text_; }

  private:
    std::string text_;
    int blocks_ = 0;
};

inline constexpr const char* kY = "{/:Italic y}/{/:Italic d}";
inline constexpr const char* kSingleTitle = "single particle (no collisions)";
inline constexpr const char* kGroupTitle = "group (with collisions)";

// The top of the profile axis for two runs (either may be nullptr), in y/d.
double profile_top(const RunData* a, const RunData* b);
// The ±k standard-error band of one profile column as closed polygons in (x, y/d) (its data
// block, or -1 when empty).
int write_band(DataFile& df, const Profile& p, bool pdf, double ymax, const std::string& what);
// The runs' files with their roles and hashes, for a figure's sources.
std::vector<std::string> sources_of(std::initializer_list<const RunData*> runs);
// What every plot writer starts with: the figure's file stem, one-line title, size (px at 96
// dpi) and inputs, from which FigureSet::render writes the script's header and terminals.
Figure new_figure(std::string name, std::string title, int width, int height,
                  std::vector<std::string> sources);
// An empty frame saying why: gnuplot refuses a plot whose points are all undefined.
std::string empty_panel(const std::string& why);
// "plot a, b, ...", or an empty frame when there is nothing to draw.
std::string plot_command(const std::vector<std::string>& plots, const std::string& separator);
// Dotted lines at the layers of the findings' tests.
std::string layer_marks(double ymax);

// One run's line in a plot: its data block and the columns it draws ("2:1").
struct RunLine {
    int block;
    const char* columns;
};
// The single-particle line (linetype 1) and the group line (linetype 2) of a plot, in that
// order, each only when it is drawn: "DATA index B using COLUMNS with STYLE lt K title ...",
// or notitle when `titled` is false.
void add_run_lines(std::vector<std::string>& plots, bool single, RunLine single_line, bool group,
                   RunLine group_line, const char* style, bool titled = true);

}  // namespace bedload::report
