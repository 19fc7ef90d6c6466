// Internal API of the feature pre-process (issue 5; Faraj et al. 2016,
// section 4.8). The pieces, in the order the remesher runs them:
//   outer_boundary        the facets between a material and an imaginary tet
//   crease_edges          edges whose facet normals differ by more than the angle
//   prune_short_creases   pieces under the target length dropped
//   segment_by_creases    regions = facet components cut by crease edges
//   segment_vsa           regions = Variational Shape Approximation proxies
//   label_imaginary_tets  imaginary critical edges split, then the facet
//                         regions flooded into the imaginary tets (labels
//                         imaginary_region_label(k), see types.hpp)
//   prepare_features      all of the above plus the user polylines (tagged
//                         edges) for the remesher; export_features writes the
//                         preserved features into the output
#pragma once

#include "features/edge_tags.hpp"
#include "remesh/feature_complex.hpp"

#include <mavr/features.hpp>
#include <mavr/tet_mesh.hpp>

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace mavr::features {

struct OuterBoundary {
    std::vector<std::array<VertexId, 3>> facets;  ///< outward of the material
    std::vector<TetId> material_tet;
    std::vector<Vec3> normal;                     ///< unit, outward
    std::vector<double> area;
    /// Facet across edge (v[k], v[k+1]) of each facet; -1 where the edge does
    /// not have exactly two outer facets (the segmentations never cross it).
    std::vector<std::array<int, 3>> neighbor;
    std::size_t size() const { return facets.size(); }
    /// Angle in degrees between the normals of facet f and its k-th neighbour.
    double angle(std::size_t f, int k) const;
};

/// Which tets the outer boundary's facets face: the imaginary layer's, or,
/// in a mesh without one (its boundary self-intersects, TetGen refused it),
/// the dummy tets around the material.
enum class OuterSide { Imaginary, Dummy };

OuterBoundary outer_boundary(const TetMesh& mesh, OuterSide side = OuterSide::Imaginary);

/// Crease edges (sorted): edges of two outer facets whose normals are more
/// than `angle_degrees` apart.
std::vector<std::array<VertexId, 2>> crease_edges(const OuterBoundary& boundary, double angle_degrees);
/// Drops the crease pieces shorter than `factor` times `target` at their
/// middle: dangling chains (an end no other crease goes on from) and closed
/// loops (three times that: a loop needs three edges), and connected crease
/// networks whose bounding box has a shorter diagonal; repeated, since a
/// dropped spur can leave another one dangling. Other chains between two
/// junctions stay (the regions they border need them). Returns the edges dropped;
/// `creases` stays sorted. No target or factor <= 0: nothing is dropped.
std::size_t prune_short_creases(const TetMesh& mesh, std::vector<std::array<VertexId, 2>>& creases,
                                const std::function<double(const Vec3&)>& target, double factor);
/// Regions: the components of the facet graph cut at `creases` (sorted).
std::vector<int> segment_by_creases(const OuterBoundary& boundary, const std::vector<std::array<VertexId, 2>>& creases);
/// segment_by_creases of all crease_edges at `angle_degrees`.
std::vector<int> segment_by_angle(const OuterBoundary& boundary, double angle_degrees);

struct VsaOptions {
    int proxies = 0;         ///< stop at this many proxies (0: error bound)
    double error = 0.02;     ///< stop when total L2,1 error / total area <= error
    int max_proxies = 256;
    int lloyd_iterations = 20;
    double merge_angle = 40; ///< merge adjacent regions whose border is not sharp at this angle (0: never)
};
struct VsaResult {
    std::vector<int> region;  ///< per facet, 0-based, by first facet
    int proxies = 0;          ///< proxies VSA ended with (before merging)
    double error = 0;         ///< normalized L2,1 error of the final proxies
    int regions = 0;          ///< after merging
};
VsaResult segment_vsa(const OuterBoundary& boundary, const VsaOptions& options);

/// Number of regions (max + 1).
int region_count(const std::vector<int>& region);

/// Feature chains: the edges between facets of different regions plus
/// `extra` edges, cut into polylines at vertices of degree other than 2 (and
/// at `corners`); a closed loop repeats its first vertex at the end.
std::vector<std::vector<VertexId>> region_border_chains(const OuterBoundary& boundary, const std::vector<int>& region,
                                                        const std::vector<std::array<VertexId, 2>>& extra = {});
/// The edges of `creases` (sorted) that do not separate two regions.
std::vector<std::array<VertexId, 2>> open_creases(const OuterBoundary& boundary, const std::vector<int>& region,
                                                  const std::vector<std::array<VertexId, 2>>& creases);

struct LabellingStats {
    std::size_t critical_edges_split = 0;
    std::size_t tets_labelled = 0;
    std::size_t tets_unreached = 0;  ///< imaginary tets left with label 0 (not connected to a facet)
    /// Outer boundary vertices whose imaginary labels are not exactly the
    /// regions of their facets (a spurious junction; 0 expected).
    std::size_t spurious_vertices = 0;
};
/// Splits the imaginary critical edges (both ends on the outer boundary, only
/// imaginary tets around) and labels every imaginary tet with the region of
/// the facets it is flooded from. `region` is per facet of `boundary`, whose
/// facets stay valid (critical edges are no facet edges).
LabellingStats label_imaginary_tets(TetMesh& mesh, const OuterBoundary& boundary, const std::vector<int>& region);

/// Chains of tagged edges cut at vertices of degree other than 2, at corners
/// and where the reference changes, each given its own polyline id (1, 2, ...).
void tag_polylines(const std::vector<std::array<VertexId, 2>>& edges, const std::vector<Label>& refs,
                   const std::vector<VertexId>& corners, EdgeTags& tags);

/// The polylines and corners of a feature file embedded into the mesh
/// (embed_curves.cpp): every point snapped to a vertex, inserted on its
/// interface facet or edge where there is none, consecutive points joined by
/// a mesh edge or a path of interface edges.
struct EmbeddedPolylines {
    std::vector<std::array<VertexId, 2>> edges;  ///< the chains' edges
    std::vector<Label> refs;                     ///< per edge: its file polyline's reference
    std::map<Label, std::vector<Vec3>> geometry; ///< per reference: the file polyline's points
    std::vector<VertexId> points;                ///< the vertex of every polyline point
    std::vector<VertexId> corners;               ///< the vertex of every file corner
    std::vector<VertexId> turns;                 ///< points where the polyline turns by more than the angle
    std::size_t on_faces = 0, on_edges = 0;      ///< vertices inserted in a facet, on an edge
    std::size_t snapped = 0;                     ///< points put on an existing vertex moved onto them
    std::size_t projected = 0;                   ///< of those, not at the exact point (it would invert a tet)
    double projected_distance = 0;               ///< largest distance of those to their point
    std::size_t path_edges = 0;
    std::size_t crossings = 0;                   ///< vertices inserted where a segment crosses a facet edge
    std::size_t snapped_crossings = 0;           ///< crossings next to a vertex: that vertex moved onto the segment
    std::size_t cut_fallbacks = 0;               ///< segments (partly) joined by a shortest path instead
    std::size_t moved = 0;                       ///< extra chain vertices moved towards the curve
    double left_distance = 0;                    ///< largest distance of an extra vertex to its place after that
};
/// Embeds `set` (errors name its file and line). Tagged edges of `tags` are
/// avoided by the paths and stay tagged when split. `turn_angle`: degrees.
EmbeddedPolylines embed_polylines(TetMesh& mesh, const FeatureSet& set, double turn_angle, EdgeTags& tags);

/// Per polyline id (tag) of a --feature-curves polyline: the user's points.
using CurveGeometry = std::map<std::int32_t, std::vector<Vec3>>;

struct Prepared {
    EdgeTags tags;
    std::vector<VertexId> corners;  ///< vertices that must be corners (user corners, frozen vertices)
    FeatureSet input_features;      ///< detected creases and user curves as polylines
    /// Per polyline id (tag) of a --feature-curves polyline: the user's
    /// points, the remesher's model of that curve (the chain of mesh edges is
    /// only near it where the points were free).
    CurveGeometry curve_geometry;
    std::string summary;
    bool creases_kept = false;  ///< detected creases were kept (--features auto may keep none)
};
/// Runs the feature pre-process on the remesher's mesh (built from `data`,
/// whose vertex indices it shares). `target` (the remesher's target edge
/// length, if known) lets detected creases shorter than
/// options.min_crease_length targets be dropped. Throws Error for a bad user
/// feature.
Prepared prepare_features(TetMesh& mesh, const MeshData& data, const FeatureOptions& options,
                          const std::function<double(const Vec3&)>& target = {});
/// Marks the required corners in `kinds` (after classify_all).
void apply_corners(const Prepared& prepared, std::vector<VertexKind>& kinds);
/// Adds the preserved feature edges and corners of `mesh` to `out` (built by
/// to_mesh_data with `vertex_map`).
void export_features(const TetMesh& mesh, const std::vector<VertexKind>& kinds, const EdgeTags& tags,
                     const std::vector<VertexId>& user_corners, const std::vector<std::uint32_t>& vertex_map,
                     MeshData& out);

}  // namespace mavr::features
