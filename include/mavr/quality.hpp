// Element quality (dihedral angles, radius ratio), edge statistics and the
// topological signature of the material complex, as a report that `mavr info`
// prints and writes as JSON and SVG. The numbers follow the definitions of
// ../shared/tools/meshcheck so that both agree on the same file.
#pragma once

#include <mavr/mesh_data.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mavr {

struct TetQuality {
    double volume = 0.0;          ///< signed, positive for a well-oriented tet
    double min_dihedral = 0.0;    ///< degrees
    double max_dihedral = 0.0;    ///< degrees
    double radius_ratio = 0.0;    ///< 3 r_in / R, 1 for the regular tet, 0 if flat
};

TetQuality tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// The six dihedral angles (degrees) at edges (01,02,03,12,13,23).
std::array<double, 6> dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// Topological signature of the labeled complex (labels > 0; labels <= 0 are
/// the outside), with meshcheck's definitions: per label (face-connected
/// components, Euler characteristic), per interface pair "a-b" (edge-connected
/// components, Euler characteristic), 1-junction polylines per label set,
/// corner count, non-manifold faces.
struct TopologySignature {
    struct Cell { int components = 0; long long euler = 0; bool operator==(const Cell&) const = default; };
    std::map<Label, Cell> labels;
    std::map<std::string, Cell> interfaces;   ///< key "lo-hi"
    std::map<std::string, int> polylines;     ///< key "l1/l2/l3"
    int corners = 0;
    int nonmanifold_faces = 0;
    int feature_edges = 0;
    bool operator==(const TopologySignature&) const = default;
};

TopologySignature topology_signature(const MeshData& mesh);

/// meshcheck's verdict: same labels, interfaces, 1-junction polylines,
/// corners and non-manifold faces (feature_edges is an edge count, which
/// changes with the resolution, not a topological invariant).
bool same_topology(const TopologySignature& a, const TopologySignature& b);

struct QualityReportOptions {
    std::optional<double> target_edge_length;
    /// A spatially varying target (a sizing field): also report the fraction
    /// of edges within [4/5, 4/3] of the target at their midpoint.
    std::function<double(const Vec3&)> sizing;
};

struct QualityReport {
    std::size_t vertices = 0, tets = 0, tets_background = 0;
    std::map<Label, std::size_t> tets_per_label;
    std::size_t inverted_or_flat = 0;
    double dihedral_min = 0, dihedral_max = 0;
    std::vector<std::size_t> dihedral_hist;      ///< 18 bins of 10 degrees, all 6 angles of every tet
    std::map<int, std::size_t> tets_min_dihedral_below;  ///< 5,10,15,20,30 degrees
    std::map<int, std::size_t> tets_max_dihedral_above;  ///< 150,160,170 degrees
    double radius_ratio_min = 0, radius_ratio_mean = 0;
    std::vector<std::size_t> radius_ratio_hist;  ///< 10 bins over [0,1]
    double edge_length_min = 0, edge_length_mean = 0, edge_length_max = 0;
    std::optional<double> target_edge_length;
    std::optional<double> edges_within_target;   ///< fraction in [4/5, 4/3] of the target
    std::optional<double> edges_within_local_target;  ///< same, of the sizing field at the midpoint
    /// Fractions of the edges shorter than 4/5 and longer than 4/3 of their
    /// target (the sizing field's when given, else the uniform one): whether
    /// the misses are a mesh too fine or too coarse.
    std::optional<double> edges_shorter_than_target, edges_longer_than_target;
    TopologySignature signature;
};

/// Quality over the material tets (label > 0), as meshcheck computes it.
QualityReport quality_report(const MeshData& mesh, const QualityReportOptions& options = {});

nlohmann::json to_json(const QualityReport& report);
nlohmann::json to_json(const TopologySignature& signature);
std::string to_text(const QualityReport& report);
/// The dihedral and radius-ratio histograms as a self-contained SVG picture.
std::string to_svg(const QualityReport& report, const std::string& title);

}  // namespace mavr
