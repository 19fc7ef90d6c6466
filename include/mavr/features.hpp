// Features (issue 5; Faraj et al. 2016, section 4.8): sharp creases of the
// outer boundary detected by a dihedral-angle threshold or by Variational
// Shape Approximation, and user-given polylines and corners.
//
// Polyline text format (read by --feature-curves, written by --write-features;
// anything whose name does not end in .mesh/.meshb):
//
//     # comment (also after data, from '#' to the end of the line)
//     polyline N [REF]     N >= 2 points follow, one "x y z" per line;
//     x y z                a closed curve repeats its first point at the end
//     ...
//     corner x y z         one corner (a vertex kept exactly)
//
// A point within 1e-6 of the bounding-box diagonal of a mesh vertex is that
// vertex. Any other point (and corner) must lie on an interface or the outer
// boundary (within a quarter of the nearest facet's longest edge): it is
// inserted there as a new vertex, at the point exactly when no tet inverts.
// Consecutive points are joined by their mesh edge or else by a path of
// interface edges near the segment; the remesher then keeps the chain as one
// 1-junction and slides its vertices onto the polyline (a polyline through a
// volume must follow mesh edges). A Medit file (.mesh/.meshb) with Vertices,
// Edges (with references), Corners and RequiredVertices is read the same way,
// by coordinates.
#pragma once

#include <mavr/types.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace mavr {

struct FeaturePolyline {
    std::vector<Vec3> points;
    Label ref = 0;
    std::size_t line = 0;  ///< where it starts in its file (0: unknown), for messages
};

struct FeatureSet {
    std::vector<FeaturePolyline> polylines;
    std::vector<Vec3> corners;
    std::vector<std::size_t> corner_lines;  ///< file line of each corner (0: unknown)
    std::string source;                     ///< file name, for messages
    bool empty() const { return polylines.empty() && corners.empty(); }
};

/// Parses the polyline text format; errors name `name`:line.
FeatureSet parse_feature_polylines(const std::string& text, const std::string& name);
/// Reads a feature file: Medit (.mesh/.meshb) or the polyline text format.
FeatureSet read_feature_file(const std::filesystem::path& path);
/// Writes the polyline text format, or Medit Vertices/Edges/Corners for a
/// .mesh/.meshb name (atomically).
void write_feature_file(const std::filesystem::path& path, const FeatureSet& features);
std::string format_feature_polylines(const FeatureSet& features);

/// Auto: angle detection, kept only where the creases look like the edges of
/// a piecewise smooth boundary (src/features/prepare.cpp says how it judges).
enum class FeatureDetection { None, Angle, Vsa, Auto };

struct FeatureOptions {
    FeatureDetection detection = FeatureDetection::Auto;
    /// Angle (degrees) between the normals of two adjacent outer boundary
    /// facets above which their common edge is a crease (MMG's -ar). With VSA,
    /// adjacent proxy regions whose border has fewer than 3/4 of its edges
    /// sharper than it are merged (0: keep every proxy region).
    double angle = 40.0;
    int vsa_proxies = 0;     ///< VSA: stop at this many proxies (0: use the error bound)
    double vsa_error = 0.0;  ///< VSA: stop when the L2,1 error per unit area is below (0: default 0.02)
    /// Use the input's own Edges (+Ridges), Corners and RequiredVertices sections.
    bool use_input_features = false;
    FeatureSet curves;       ///< user polylines and corners (--feature-curves)
    /// The input feature vertices (the points of user polylines, the vertices
    /// of input Edges and detected creases) become corners: kept at their
    /// exact input position.
    bool freeze_vertices = false;
    /// Crease edges that do not bound a region (an open crease dying out on a
    /// smooth surface, a sharp stretch of a merged VSA border) are kept as
    /// tagged polylines.
    bool keep_open_creases = true;
    /// Detected creases (angle or VSA) shorter than this many target edge
    /// lengths are dropped when they dangle or close on themselves: below the
    /// output's resolution, their fixed corners would only force slivers
    /// (0: keep every crease).
    double min_crease_length = 1.0;

    bool active() const {
        return detection != FeatureDetection::None || use_input_features || !curves.empty();
    }
    /// Features the user asked for by name (auto, the default, only counts
    /// when it keeps creases).
    bool requested() const {
        return use_input_features || !curves.empty() ||
               (detection != FeatureDetection::None && detection != FeatureDetection::Auto);
    }
};

}  // namespace mavr
