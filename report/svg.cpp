#include "report/svg.hpp"

#include <cctype>
#include <set>

namespace bedload::report {

namespace {

bool is_space(char c) {
    return std::isspace(static_cast<unsigned char>(c)) != 0;
}

// At `pos`, an attribute `name=` followed by a quote; returns the quote's index or npos.
std::size_t attribute_at(const std::string& s, std::size_t pos, const std::string& name) {
    if (s.compare(pos, name.size(), name) != 0) return std::string::npos;
    std::size_t q = pos + name.size();
    while (q < s.size() && is_space(s[q])) ++q;
    if (q >= s.size() || s[q] != '=') return std::string::npos;
    ++q;
    while (q < s.size() && is_space(s[q])) ++q;
    if (q >= s.size() || (s[q] != '"' && s[q] != '\'')) return std::string::npos;
    return q;
}

// Visits each id definition and each local reference; `edit` returns the replacement name.
template <class OnId, class OnRef>
std::string scan(const std::string& s, OnId on_id, OnRef on_ref) {
    std::string out;
    out.reserve(s.size() + s.size() / 16);
    std::size_t i = 0;
    while (i < s.size()) {
        const bool boundary = i > 0 && (is_space(s[i - 1]) || s[i - 1] == ':');
        if (boundary && s[i - 1] != ':') {
            const std::size_t q = attribute_at(s, i, "id");
            if (q != std::string::npos) {
                const char quote = s[q];
                const std::size_t end = s.find(quote, q + 1);
                if (end != std::string::npos) {
                    out.append(s, i, q + 1 - i);
                    out += on_id(s.substr(q + 1, end - q - 1));
                    out += quote;
                    i = end + 1;
                    continue;
                }
            }
        }
        if (boundary) {
            const std::size_t q = attribute_at(s, i, "href");
            if (q != std::string::npos && q + 1 < s.size() && s[q + 1] == '#') {
                const char quote = s[q];
                const std::size_t end = s.find(quote, q + 1);
                if (end != std::string::npos) {
                    out.append(s, i, q + 2 - i);
                    out += on_ref(s.substr(q + 2, end - q - 2));
                    out += quote;
                    i = end + 1;
                    continue;
                }
            }
        }
        if (s.compare(i, 5, "url(#") == 0) {
            const std::size_t end = s.find(')', i);
            if (end != std::string::npos) {
                out += "url(#";
                out += on_ref(s.substr(i + 5, end - i - 5));
                out += ')';
                i = end + 1;
                continue;
            }
        }
        out += s[i++];
    }
    return out;
}

}  // namespace

std::vector<std::string> svg_ids(const std::string& text) {
    std::vector<std::string> ids;
    scan(
        text,
        [&](const std::string& id) {
            ids.push_back(id);
            return id;
        },
        [](const std::string& r) { return r; });
    return ids;
}

std::vector<std::string> svg_references(const std::string& text) {
    std::vector<std::string> refs;
    scan(
        text, [](const std::string& id) { return id; },
        [&](const std::string& r) {
            refs.push_back(r);
            return r;
        });
    return refs;
}

std::string inline_svg(const std::string& svg, const std::string& prefix) {
    std::size_t start = svg.find("<svg");
    if (start == std::string::npos) return {};
    std::string body = svg.substr(start);
    // Drop the root's fixed size (keep its viewBox) so the page's CSS decides the width.
    const std::size_t root_end = body.find('>');
    if (root_end != std::string::npos) {
        std::string root = body.substr(0, root_end);
        for (const char* attr : {"width", "height"}) {
            for (std::size_t p = 0; p < root.size(); ++p) {
                if (!is_space(root[p])) continue;
                const std::size_t q = attribute_at(root, p + 1, attr);
                if (q == std::string::npos) continue;
                const std::size_t end = root.find(root[q], q + 1);
                if (end == std::string::npos) break;
                root.erase(p, end + 1 - p);
                break;
            }
        }
        body = root + body.substr(root_end);
    }
    const std::vector<std::string> ids = svg_ids(body);
    const std::set<std::string> known(ids.begin(), ids.end());
    return scan(
        body, [&](const std::string& id) { return prefix + "-" + id; },
        [&](const std::string& r) { return known.count(r) ? prefix + "-" + r : r; });
}

}  // namespace bedload::report
