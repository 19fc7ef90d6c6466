// The quality report as JSON and as text.
//
// JSON: the keys and layout of `meshcheck stats --json`
// (../shared/tools/meshcheck) wherever both have the value, so that the two
// can be compared key by key: counts, dihedral and radius-ratio statistics and
// histograms, threshold maps keyed by the threshold as a string, edge lengths,
// tets_per_label, feature_edges, the signature object exactly as meshcheck
// writes it, and "edges_within_4/5_4/3_of_target" when a target is given.
// Added keys: "target_edge_length" and "summary" (counts of the feature
// complex: labels, components, interfaces, 1-junction curves, corners).
//
// Text: the readable summary that `mavr info` prints.
#include <mavr/quality.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <string>

namespace mavr {
namespace {

nlohmann::json cell_json(const TopologySignature::Cell& c) {
    return {{"components", c.components}, {"euler", c.euler}};
}

template <class Map>
nlohmann::json counts_by_key(const Map& m) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [key, value] : m) j[fmt::format("{}", key)] = value;
    return j;
}

int junction_curves(const TopologySignature& s) {
    return std::accumulate(s.polylines.begin(), s.polylines.end(), 0,
                           [](int n, const auto& kv) { return n + kv.second; });
}

int total_components(const TopologySignature& s) {
    return std::accumulate(s.labels.begin(), s.labels.end(), 0,
                           [](int n, const auto& kv) { return n + kv.second.components; });
}

nlohmann::json summary_json(const TopologySignature& s) {
    return {{"labels", s.labels.size()},
            {"components", total_components(s)},
            {"interfaces", s.interfaces.size()},
            {"junction_curves", junction_curves(s)},
            {"corners", s.corners},
            {"feature_edges", s.feature_edges},
            {"nonmanifold_faces", s.nonmanifold_faces}};
}

// ---- text ----------------------------------------------------------------

constexpr int kBarWidth = 40;

std::string bar(std::size_t count, std::size_t largest) {
    if (largest == 0 || count == 0) return {};
    const auto n = std::max<std::size_t>(1, count * kBarWidth / largest);
    return std::string(n, '#');
}

void append_histogram(std::string& out, const std::vector<std::size_t>& counts, double lo, double step,
                      int precision) {
    const std::size_t largest = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
    for (std::size_t i = 0; i < counts.size(); ++i) {
        const double a = lo + step * static_cast<double>(i), b = a + step;
        const char close = i + 1 == counts.size() ? ']' : ')';
        const auto hashes = bar(counts[i], largest);
        out += fmt::format("    [{:>5.{}f}, {:>5.{}f}{} {:>10}{}{}\n", a, precision, b, precision, close, counts[i],
                           hashes.empty() ? "" : "  ", hashes);
    }
}

std::string plural(std::size_t n, const char* word) {
    return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s");
}

void append_labels(std::string& out, const QualityReport& r) {
    out += fmt::format("  {:>8} {:>12} {:>11} {:>6}\n", "label", "tets", "components", "euler");
    for (const auto& [label, n] : r.tets_per_label) {
        const auto it = r.signature.labels.find(label);
        const auto cell = it == r.signature.labels.end() ? TopologySignature::Cell{} : it->second;
        out += fmt::format("  {:>8} {:>12} {:>11} {:>6}\n", label, n, cell.components, cell.euler);
    }
}

void append_quality(std::string& out, const QualityReport& r) {
    out += fmt::format("dihedral angle: min {:.3f} deg, max {:.3f} deg\n", r.dihedral_min, r.dihedral_max);
    out += "  tets with min angle";
    for (const auto& [deg, n] : r.tets_min_dihedral_below) out += fmt::format("  < {}: {}", deg, n);
    out += "\n  tets with max angle";
    for (const auto& [deg, n] : r.tets_max_dihedral_above) out += fmt::format("  > {}: {}", deg, n);
    out += "\n  all angles, 10-degree bins:\n";
    append_histogram(out, r.dihedral_hist, 0.0, 10.0, 0);
    out += fmt::format("radius ratio (3 r_in / R): min {:.4f}, mean {:.4f}\n", r.radius_ratio_min,
                       r.radius_ratio_mean);
    append_histogram(out, r.radius_ratio_hist, 0.0, 0.1, 1);
    out += fmt::format("edge length: min {:.6g}, mean {:.6g}, max {:.6g}\n", r.edge_length_min,
                       r.edge_length_mean, r.edge_length_max);
    if (r.target_edge_length && r.edges_within_target)
        out += fmt::format("  target {:.6g}: {:.1f}% of the edges within [4/5, 4/3] of it\n",
                           *r.target_edge_length, 100.0 * *r.edges_within_target);
    if (r.edges_within_local_target)
        out += fmt::format("  sizing field: {:.1f}% of the edges within [4/5, 4/3] of the local target\n",
                           100.0 * *r.edges_within_local_target);
    if (r.edges_shorter_than_target && r.edges_longer_than_target)
        out += fmt::format("  {:.1f}% shorter than 4/5, {:.1f}% longer than 4/3 of their target\n",
                           100.0 * *r.edges_shorter_than_target, 100.0 * *r.edges_longer_than_target);
    out += fmt::format("inverted or flat tets: {}\n", r.inverted_or_flat);
}

void append_complex(std::string& out, const TopologySignature& s) {
    out += fmt::format("feature complex: {}, {} (1-junctions), {}; {}, {}\n",
                       plural(s.interfaces.size(), "interface"),
                       plural(static_cast<std::size_t>(junction_curves(s)), "curve"),
                       plural(static_cast<std::size_t>(s.corners), "corner"),
                       plural(static_cast<std::size_t>(s.feature_edges), "feature edge"),
                       plural(static_cast<std::size_t>(s.nonmanifold_faces), "non-manifold face"));
    for (const auto& [key, c] : s.interfaces)
        out += fmt::format("  interface {:<9} {}, euler {}\n", key,
                           plural(static_cast<std::size_t>(c.components), "component"), c.euler);
    for (const auto& [key, n] : s.polylines)
        out += fmt::format("  curves of {:<10} {}\n", key, n);
}

}  // namespace

nlohmann::json to_json(const TopologySignature& s) {
    nlohmann::json labels = nlohmann::json::object();
    for (const auto& [label, c] : s.labels) labels[std::to_string(label)] = cell_json(c);
    nlohmann::json interfaces = nlohmann::json::object();
    for (const auto& [key, c] : s.interfaces) interfaces[key] = cell_json(c);
    return {{"labels", labels},
            {"interfaces", interfaces},
            {"polylines", counts_by_key(s.polylines)},
            {"corners", s.corners},
            {"nonmanifold_faces", s.nonmanifold_faces}};
}

nlohmann::json to_json(const QualityReport& r) {
    nlohmann::json j = {
        {"vertices", r.vertices},
        {"tets", r.tets},
        {"tets_background", r.tets_background},
        {"inverted_or_flat", r.inverted_or_flat},
        {"dihedral_min", r.dihedral_min},
        {"dihedral_max", r.dihedral_max},
        {"dihedral_hist_deg", r.dihedral_hist},
        {"tets_min_dihedral_below", counts_by_key(r.tets_min_dihedral_below)},
        {"tets_max_dihedral_above", counts_by_key(r.tets_max_dihedral_above)},
        {"radius_ratio_min", r.radius_ratio_min},
        {"radius_ratio_mean", r.radius_ratio_mean},
        {"radius_ratio_hist", r.radius_ratio_hist},
        {"edge_length_mean", r.edge_length_mean},
        {"edge_length_min", r.edge_length_min},
        {"edge_length_max", r.edge_length_max},
        {"tets_per_label", counts_by_key(r.tets_per_label)},
        {"feature_edges", r.signature.feature_edges},
        {"signature", to_json(r.signature)},
        {"summary", summary_json(r.signature)},
    };
    if (r.target_edge_length) j["target_edge_length"] = *r.target_edge_length;
    if (r.edges_within_target) j["edges_within_4/5_4/3_of_target"] = *r.edges_within_target;
    if (r.edges_within_local_target) j["edges_within_4/5_4/3_of_local_target"] = *r.edges_within_local_target;
    if (r.edges_shorter_than_target) j["edges_below_4/5_of_target"] = *r.edges_shorter_than_target;
    if (r.edges_longer_than_target) j["edges_above_4/3_of_target"] = *r.edges_longer_than_target;
    return j;
}

std::string to_text(const QualityReport& r) {
    std::string out = fmt::format("{} vertices, {} material tets ({} background), {}\n", r.vertices, r.tets,
                                  r.tets_background, plural(r.tets_per_label.size(), "label"));
    append_labels(out, r);
    append_quality(out, r);
    append_complex(out, r.signature);
    return out;
}

}  // namespace mavr
