// The HTML page: numbered sections and figures, tables, and the screen and print styles.
#pragma once
#include <string>
#include <vector>

namespace bedload::report {

// The stylesheet: screen, and print on A4 with no page breaks inside figures and tables.
std::string page_css();

class Page {
  public:
    // Starts a numbered section; returns its anchor.
    std::string section(const std::string& id, const std::string& title);
    void subsection(const std::string& title);
    void html(const std::string& s) { body_ += s; }
    void para(const std::string& s) { body_ += "<p>" + s + "</p>\n"; }
    // A figure with its number; `inner` is inline SVG or an <img>/<video>.
    // Returns "Figure N" for cross-references.
    std::string figure(const std::string& id, const std::string& inner, const std::string& caption,
                       const std::string& cls = "plot");
    // The number the next figure will get, for text written before it.
    std::string next_figure() const;
    // A table: header cells and rows of cells (HTML); `numeric` marks right-aligned columns.
    void table(const std::vector<std::string>& head,
               const std::vector<std::vector<std::string>>& rows, const std::string& caption = "",
               const std::vector<bool>& numeric = {},
               const std::vector<std::string>& row_classes = {});
    std::string document(const std::string& title, const std::string& header) const;

  private:
    std::string body_;
    struct Entry {
        std::string id, title;
    };
    std::vector<Entry> toc_;
    int sections_ = 0, subsections_ = 0, figures_ = 0, tables_ = 0;
};

}  // namespace bedload::report
