// What the user writes for sizing: regions, per-material sizes, Medit .sol.
#include <mavr/sizing.hpp>

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace mavr {

namespace {

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : text) {
        if (c == sep) {
            parts.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    parts.push_back(cur);
    return parts;
}

std::optional<double> to_double(const std::string& s) {
    if (s.empty()) return std::nullopt;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc{} || end != s.data() + s.size()) return std::nullopt;
    return v;
}

double parse_size(const std::string& s, const std::string& what) {
    const auto v = to_double(s);
    if (!v) throw Error(fmt::format("{}: '{}' is not a number", what, s));
    if (!(std::isfinite(*v) && *v > 0)) throw Error(fmt::format("{}: the size must be a positive number (got {})", what, s));
    return *v;
}

}  // namespace

SizingRegion parse_sizing_region(const std::string& text) {
    const std::string what = fmt::format("--size-region {}", text);
    const auto colon = text.find(':'), eq = text.rfind('=');
    if (colon == std::string::npos || eq == std::string::npos || eq < colon)
        throw Error(fmt::format("{}: expected box:x0,y0,z0,x1,y1,z1=h or sphere:cx,cy,cz,r=h", what));
    SizingRegion r;
    r.text = text;
    const std::string shape = text.substr(0, colon);
    const auto numbers = split(text.substr(colon + 1, eq - colon - 1), ',');
    std::vector<double> v;
    for (const auto& s : numbers) {
        const auto d = to_double(s);
        if (!d || !std::isfinite(*d)) throw Error(fmt::format("{}: '{}' is not a number", what, s));
        v.push_back(*d);
    }
    r.size = parse_size(text.substr(eq + 1), what);
    if (shape == "box") {
        if (v.size() != 6) throw Error(fmt::format("{}: a box takes 6 numbers x0,y0,z0,x1,y1,z1 (got {})", what, v.size()));
        const Vec3 a(v[0], v[1], v[2]), b(v[3], v[4], v[5]);
        r.shape = SizingRegion::Shape::Box;
        r.lo = a.cwiseMin(b);
        r.hi = a.cwiseMax(b);
    } else if (shape == "sphere") {
        if (v.size() != 4) throw Error(fmt::format("{}: a sphere takes 4 numbers cx,cy,cz,r (got {})", what, v.size()));
        r.shape = SizingRegion::Shape::Sphere;
        r.centre = Vec3(v[0], v[1], v[2]);
        r.radius = v[3];
        if (!(r.radius > 0)) throw Error(fmt::format("{}: the radius must be positive (got {})", what, v[3]));
    } else {
        throw Error(fmt::format("{}: unknown shape '{}' (box or sphere)", what, shape));
    }
    return r;
}

std::map<Label, double> parse_label_sizes(const std::string& text) {
    std::map<Label, double> sizes;
    for (const auto& item : split(text, ',')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) throw Error(fmt::format("--label-size: '{}' is not of the form label=size", item));
        const std::string ls = item.substr(0, eq);
        Label l = 0;
        const auto [end, ec] = std::from_chars(ls.data(), ls.data() + ls.size(), l);
        if (ls.empty() || ec != std::errc{} || end != ls.data() + ls.size())
            throw Error(fmt::format("--label-size: '{}' is not an integer label", ls));
        if (l <= 0) throw Error(fmt::format("--label-size: label {} is not a material (materials are > 0)", l));
        sizes[l] = parse_size(item.substr(eq + 1), fmt::format("--label-size {}", l));
    }
    return sizes;
}

std::vector<double> read_medit_sol(const std::filesystem::path& path, std::size_t expected_vertices) {
    std::ifstream in(path);
    const std::string name = path.string();
    if (!in) throw Error(fmt::format("{}: cannot open", name));
    // Tokenise with line numbers; '#' starts a comment.
    struct Token { std::string text; int line; };
    std::vector<Token> tokens;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::istringstream ls(line);
        std::string tok;
        while (ls >> tok) tokens.push_back({tok, line_no});
    }
    std::size_t pos = 0;
    auto fail = [&](const std::string& msg) -> Error {
        const int at = pos < tokens.size() ? tokens[pos].line : line_no;
        return Error(fmt::format("{}:{}: {}", name, at, msg));
    };
    auto next = [&](const char* what) -> const Token& {
        if (pos >= tokens.size()) throw fail(fmt::format("unexpected end of file (expected {})", what));
        return tokens[pos++];
    };
    auto integer = [&](const char* what) {
        const Token& t = next(what);
        long long v = 0;
        const auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), v);
        if (ec != std::errc{} || end != t.text.data() + t.text.size()) {
            --pos;
            throw fail(fmt::format("'{}' is not an integer ({})", t.text, what));
        }
        return v;
    };
    std::optional<std::vector<double>> values;
    while (pos < tokens.size()) {
        std::string key = tokens[pos++].text;
        for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (key == "meshversionformatted") {
            integer("version");
        } else if (key == "dimension") {
            const auto d = integer("dimension");
            if (d != 3) throw fail(fmt::format("Dimension {}: only 3D solutions are read", d));
        } else if (key == "solatvertices") {
            if (values) throw fail("a second SolAtVertices section");
            const auto n = integer("vertex count");
            const auto types = integer("number of solution types");
            if (n < 0) throw fail("negative vertex count");
            if (types != 1) throw fail(fmt::format("{} solution types: a sizing file holds one scalar", types));
            const auto type = integer("solution type");
            if (type != 1)
                throw fail(fmt::format("solution type {} (1 scalar, 2 vector, 3 tensor): a sizing file holds a scalar "
                                       "(isotropic size)", type));
            if (expected_vertices && static_cast<std::size_t>(n) != expected_vertices)
                throw fail(fmt::format("{} values for a mesh of {} vertices", n, expected_vertices));
            values.emplace();
            values->reserve(static_cast<std::size_t>(n));
            for (long long i = 0; i < n; ++i) {
                const Token& t = next("a size");
                const auto v = to_double(t.text);
                if (!v) {
                    --pos;
                    throw fail(fmt::format("'{}' is not a number (vertex {})", t.text, i + 1));
                }
                if (!(std::isfinite(*v) && *v > 0)) {
                    --pos;
                    throw fail(fmt::format("vertex {} has size {}: sizes must be positive", i + 1, t.text));
                }
                values->push_back(*v);
            }
        } else if (key == "end") {
            break;
        } else {
            --pos;
            throw fail(fmt::format("unexpected '{}' (a sizing file holds SolAtVertices)", tokens[pos].text));
        }
    }
    if (!values) throw Error(fmt::format("{}: no SolAtVertices section", name));
    return *values;
}

}  // namespace mavr
