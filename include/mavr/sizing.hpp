// Sizing fields (Faraj, Thiery, Boubekeur 2016, section 4.7 and Table 3):
// the target edge length as a function of space, sampled once on a voxel grid
// over the (slightly enlarged) bounding box of the reference mesh and
// interpolated trilinearly.
//
//   distance field   D(x) in [0,1]: distance from every interface facet of the
//                    reference (faces between two different labels with a
//                    material on one side, the outer boundary included),
//                    computed at the grid nodes with CGAL's AABB tree and
//                    normalised by its maximum inside the materials;
//                    l(x) = (l_V - l_B) D(x) + l_B. D is 0 within a band of
//                    half a cell diagonal (at most l_B / 4) from the facets,
//                    then linear up to
//                    the maximum: the trilinear interpolation of an unsigned
//                    distance does not vanish on the surface, and without the
//                    band interfaces got up to 2.2 l_B (quadDomainCube,
//                    l_V = 8 l_B), coarsening them (Hausdorff 1.6x uniform)
//   user fields      per-material sizes, a scalar sizing image, a per-vertex
//                    size on a background tet mesh (Medit .sol), boxes and
//                    spheres with their own size
//   combination      minimum of every field that applies at a node; nodes no
//                    field covers take the largest size of the grid
//   gradation G      h(y) <= h(x) + (G - 1) |x - y| between neighbouring grid
//                    nodes (26-neighbourhood, Dijkstra), as MMG's hgrad.
//                    A distance field is graded at G = 2 unless told
//                    otherwise (SizingSpec::kDistanceGradation says why);
//                    user fields only when asked
//
// Every bad value (zero, negative, NaN size, a file that does not cover the
// mesh, an unknown label) is an Error naming the value or the file.
#pragma once

#include <mavr/image.hpp>
#include <mavr/mesh_data.hpp>
#include <mavr/remesh.hpp>

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mavr {

class TetMesh;

/// A region of interest with its own size.
struct SizingRegion {
    enum class Shape { Box, Sphere };
    Shape shape = Shape::Box;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  ///< box corners (lo <= hi)
    Vec3 centre = Vec3::Zero();                 ///< sphere
    double radius = 0.0;
    double size = 0.0;
    std::string text;  ///< as the user wrote it (messages)
    bool contains(const Vec3& x) const;
};

/// Parses "box:x0,y0,z0,x1,y1,z1=h" or "sphere:cx,cy,cz,r=h". Throws Error.
SizingRegion parse_sizing_region(const std::string& text);

/// Parses "3=0.5,7=2" (label=size). Throws Error naming the bad item.
std::map<Label, double> parse_label_sizes(const std::string& text);

/// Reads a Medit .sol file (ASCII) holding one scalar SolAtVertices field;
/// `expected_vertices` (when > 0) must match its count. Throws Error naming
/// the file and the line.
std::vector<double> read_medit_sol(const std::filesystem::path& path, std::size_t expected_vertices = 0);

/// A per-vertex size on a background tet mesh (MMG's metric files).
struct BackgroundSizing {
    MeshData mesh;
    std::vector<double> values;  ///< one per mesh point
    std::string name;            ///< file name, for messages
};

/// What the user asked for. Absolute sizes are in the mesh's units; the
/// relative ones follow Table 3 (l_B = s_B l_0, l_V = s_V l_B, with l_0 the
/// mean interface edge length of the reference).
struct SizingSpec {
    double uniform = 0.0;        ///< base uniform size (0: none)
    double uniform_rel = 0.0;    ///< base uniform size relative to l_0
    double boundary = 0.0, volume = 0.0;          ///< l_B, l_V (distance field)
    double boundary_rel = 0.0, volume_rel = 0.0;  ///< s_B, s_V
    int distance_grid = 64;      ///< grid cells along the longest side of the box
    std::map<Label, double> label_sizes;
    std::optional<ScalarImage> image;  ///< sizing image, physical coordinates
    std::string image_name;
    std::optional<BackgroundSizing> background;
    std::vector<SizingRegion> regions;
    /// 0: off, else >= 1; unset: kDistanceGradation with a distance field,
    /// off without (user fields are the user's to grade).
    std::optional<double> gradation;
    /// The distance field's default gradation: the size grows at most as fast
    /// as the distance (slope 1). Steeper, the field asks for edges longer
    /// than the material around them holds, which no mesh follows:
    /// quadDomainCube at l_V = 8 l_B, 89% of the edges between two volume
    /// vertices short for their target, 74% of all edges in [4/5, 4/3] of it.
    /// On the sizing benchmark (cgal_sphere, cleaver_spheres, t16, hand,
    /// quadDomainCube; l_V = 8 l_B; session 18), against no gradation: edges
    /// in [4/5, 4/3] of the local target 0.868 / 0.602 / 0.840 / 0.860 /
    /// 0.735 -> 0.880 / 0.847 / 0.867 / 0.866 / 0.855, tets / uniform 0.225 /
    /// 0.411 / 0.224 / 0.180 / 0.328 -> 0.287 / 0.475 / 0.270 / 0.180 /
    /// 0.383; 1.5 keeps too many tets (0.418 / 0.588 / 0.358 / 0.243 /
    /// 0.512), 2.5 too few edges in range (0.844 / 0.801 / 0.838 / 0.860 /
    /// 0.820).
    static constexpr double kDistanceGradation = 2.0;
    /// The gradation the field is built with (0: none).
    double effective_gradation() const { return gradation.value_or(has_distance() ? kDistanceGradation : 0.0); }

    bool has_distance() const { return boundary > 0 || volume > 0 || boundary_rel > 0 || volume_rel > 0; }
    bool has_user_fields() const {
        return !label_sizes.empty() || image || background || !regions.empty();
    }
    /// Anything beyond a uniform size (then a grid is built).
    bool needs_grid() const { return has_distance() || has_user_fields() || gradation.value_or(0.0) > 0; }
    /// Throws Error for a zero, negative or NaN size, a bad grid or gradation.
    void validate() const;
};

struct SizingStats {
    double l0 = 0.0;                    ///< mean interface edge length of the reference
    double boundary = 0.0, volume = 0.0;  ///< l_B, l_V used (0 without distance field)
    double min_size = 0.0, max_size = 0.0;  ///< over the grid
    std::array<int, 3> nodes{0, 0, 0};
    std::size_t interface_facets = 0;
    double distance_max = 0.0;          ///< the raw distance that D = 1 stands for
    double band = 0.0;                  ///< distance from the facets within which D = 0 (l_B)
    double distance_seconds = 0.0;      ///< AABB tree + distance queries
    double seconds = 0.0;               ///< the whole field
    double gradation = 0.0;             ///< the gradation applied (0: none)
};

/// A target edge length sampled on a regular grid (nodes origin + cell*(i,j,k)).
class SizingField {
public:
    /// Builds the field of `spec` on `reference` (its interfaces, labels and
    /// l_0). Throws Error for bad specs and uncovered sizing files.
    static SizingField build(const TetMesh& reference, const SizingSpec& spec);
    static SizingField build(const MeshData& reference, const SizingSpec& spec);

    /// A constant grid over the box [lo, hi] (tests, uniform fields).
    static SizingField constant(const Vec3& lo, const Vec3& hi, int cells, double size);

    /// Trilinear interpolation of the node values; points outside the grid are
    /// clamped onto it.
    double operator()(const Vec3& x) const;
    /// The field as a SizingFunction (shares the grid).
    SizingFunction function() const;

    const std::array<int, 3>& nodes() const { return dims_; }
    const Vec3& origin() const { return origin_; }
    double cell() const { return cell_; }
    Vec3 node_position(int i, int j, int k) const { return origin_ + cell_ * Vec3(i, j, k); }
    double node_value(int i, int j, int k) const { return (*values_)[index(i, j, k)]; }
    /// The normalised distance D at the nodes (empty without distance field).
    const std::vector<float>& distance() const { return distance_; }
    /// The material label found at each node (0 outside every material).
    const std::vector<Label>& node_labels() const { return labels_; }
    const SizingStats& stats() const { return stats_; }
    std::size_t index(int i, int j, int k) const {
        return static_cast<std::size_t>(i) + static_cast<std::size_t>(dims_[0]) *
                                                 (static_cast<std::size_t>(j) + static_cast<std::size_t>(dims_[1]) * k);
    }

private:
    std::array<int, 3> dims_{0, 0, 0};
    Vec3 origin_ = Vec3::Zero();
    double cell_ = 1.0;
    std::shared_ptr<std::vector<double>> values_;
    std::vector<float> distance_;
    std::vector<Label> labels_;
    SizingStats stats_;
    friend struct SizingBuilder;
};

/// l_0 of Table 3: the mean length of the edges of the material interfaces
/// (faces between two labels, at least one of them a material; each edge
/// once). 0 for a mesh without interfaces.
double mean_interface_edge_length(const TetMesh& mesh);

/// Limits the node values so that h(y) <= h(x) + (G - 1) |x - y| for every
/// pair of neighbouring nodes (26-neighbourhood); values only decrease.
void apply_gradation(std::vector<double>& values, const std::array<int, 3>& dims, double cell, double gradation);

}  // namespace mavr
