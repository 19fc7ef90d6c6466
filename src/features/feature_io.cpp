// Feature files: the polyline text format (documented in mavr/features.hpp)
// and Medit files holding Vertices/Edges/Corners/RequiredVertices.
#include "features/features.hpp"
#include "io/atomic_file.hpp"

#include <mavr/io.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

namespace mavr {

namespace {

bool is_medit(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    return ext == ".mesh" || ext == ".meshb";
}

// Splits a line into whitespace-separated tokens, dropping a '#' comment.
std::vector<std::string> tokens(const std::string& line) {
    std::istringstream in(line.substr(0, line.find('#')));
    std::vector<std::string> out;
    for (std::string t; in >> t;) out.push_back(t);
    return out;
}

double number(const std::string& s, const std::string& name, std::size_t line) {
    std::size_t used = 0;
    double x = 0;
    try {
        x = std::stod(s, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != s.size() || !std::isfinite(x)) throw Error(fmt::format("{}:{}: '{}' is not a number", name, line, s));
    return x;
}

Vec3 point(const std::vector<std::string>& t, std::size_t first, const std::string& name, std::size_t line) {
    if (t.size() != first + 3)
        throw Error(fmt::format("{}:{}: expected 3 coordinates \"x y z\", got {} values", name, line, t.size() - first));
    return {number(t[first], name, line), number(t[first + 1], name, line), number(t[first + 2], name, line)};
}

}  // namespace

FeatureSet parse_feature_polylines(const std::string& text, const std::string& name) {
    FeatureSet out;
    out.source = name;
    std::istringstream in(text);
    std::string line;
    std::size_t lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        const auto t = tokens(line);
        if (t.empty()) continue;
        if (t[0] == "corner") {
            out.corners.push_back(point(t, 1, name, lineno));
            out.corner_lines.push_back(lineno);
        } else if (t[0] == "polyline") {
            if (t.size() < 2 || t.size() > 3)
                throw Error(fmt::format("{}:{}: expected \"polyline N [REF]\"", name, lineno));
            const double n = number(t[1], name, lineno);
            if (n < 2 || n != std::floor(n) || n > 1e8)
                throw Error(fmt::format("{}:{}: a polyline needs an integer number of points >= 2 (got {})", name, lineno, t[1]));
            FeaturePolyline pl;
            pl.line = lineno;
            if (t.size() == 3) pl.ref = static_cast<Label>(number(t[2], name, lineno));
            while (pl.points.size() < static_cast<std::size_t>(n)) {
                if (!std::getline(in, line))
                    throw Error(fmt::format("{}:{}: end of file inside the polyline of line {} ({} of {} points)", name,
                                            lineno, pl.line, pl.points.size(), t[1]));
                ++lineno;
                const auto p = tokens(line);
                if (p.empty()) continue;
                pl.points.push_back(point(p, 0, name, lineno));
            }
            out.polylines.push_back(std::move(pl));
        } else {
            throw Error(fmt::format("{}:{}: expected \"polyline N\" or \"corner x y z\", got '{}'", name, lineno, t[0]));
        }
    }
    return out;
}

std::string format_feature_polylines(const FeatureSet& f) {
    std::string s = "# mavr feature polylines: \"polyline N [REF]\" then N lines \"x y z\"; \"corner x y z\"\n";
    for (const auto& pl : f.polylines) {
        s += fmt::format("polyline {} {}\n", pl.points.size(), pl.ref);
        for (const Vec3& p : pl.points) s += fmt::format("{:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
    }
    for (const Vec3& p : f.corners) s += fmt::format("corner {:.17g} {:.17g} {:.17g}\n", p.x(), p.y(), p.z());
    return s;
}

FeatureSet read_feature_file(const std::filesystem::path& path) {
    const std::string name = path.string();
    if (is_medit(path)) {
        const MeshData m = read_mesh(path);
        FeatureSet out;
        out.source = name;
        std::map<Label, std::vector<std::array<VertexId, 2>>> by_ref;
        for (std::size_t i = 0; i < m.edges.size(); ++i)
            by_ref[i < m.edge_labels.size() ? m.edge_labels[i] : 0].push_back(
                {VertexId(m.edges[i][0]), VertexId(m.edges[i][1])});
        for (const auto& [ref, edges] : by_ref) {
            const features::OuterBoundary none;
            for (const auto& chain : features::region_border_chains(none, {}, edges)) {
                FeaturePolyline pl;
                pl.ref = ref;
                for (VertexId v : chain) pl.points.push_back(m.points[v.index()]);
                out.polylines.push_back(std::move(pl));
            }
        }
        for (auto v : m.corners) out.corners.push_back(m.points[v]);
        for (auto v : m.required_vertices) out.corners.push_back(m.points[v]);
        out.corner_lines.assign(out.corners.size(), 0);
        if (out.empty()) throw Error(fmt::format("{}: no Edges, Corners or RequiredVertices section", name));
        return out;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(fmt::format("{}: cannot open", name));
    std::ostringstream text;
    text << in.rdbuf();
    return parse_feature_polylines(text.str(), name);
}

void write_feature_file(const std::filesystem::path& path, const FeatureSet& f) {
    if (!is_medit(path)) {
        io::write_text_atomically(path, format_feature_polylines(f));
        return;
    }
    MeshData m;  // Vertices, Edges, Corners only
    for (const auto& pl : f.polylines) {
        const auto first = static_cast<std::uint32_t>(m.points.size());
        const bool closed = pl.points.size() > 2 && pl.points.front() == pl.points.back();
        const std::size_t n = closed ? pl.points.size() - 1 : pl.points.size();
        for (std::size_t k = 0; k < n; ++k) m.points.push_back(pl.points[k]);
        for (std::size_t k = 0; k + 1 < pl.points.size(); ++k) {
            const auto a = first + static_cast<std::uint32_t>(k), b = first + static_cast<std::uint32_t>((k + 1) % n);
            m.edges.push_back({a, b});
            m.edge_labels.push_back(pl.ref);
        }
    }
    for (const Vec3& p : f.corners) {
        m.corners.push_back(static_cast<std::uint32_t>(m.points.size()));
        m.points.push_back(p);
    }
    write_mesh(path, m);
}

}  // namespace mavr
