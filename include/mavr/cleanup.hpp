// Opt-in clean-up of a segmentation before remeshing (issue 6): small
// material islands merged into their neighbour, and voxel diagonal contacts
// resolved. Faraj et al. 2016, section 6, propose removing isolated voxels and
// small features as a preprocess, because keeping a feature far below the
// target edge length is what leaves the worst tets; segmentation tools offer
// the same as an "islands" filter (3D Slicer's Islands effect, CGAL Mesh_3's
// image preprocessing). Exact topology preservation stays the default: nothing
// here runs unless asked, and every change is listed in a CleanupReport.
#pragma once

#include <mavr/image.hpp>
#include <mavr/mesh_data.hpp>
#include <mavr/quality.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mavr {

struct CleanupOptions {
    /// Every face-connected component of one material (label > 0) whose volume
    /// is strictly below this bound is merged into the neighbouring label it
    /// shares the largest interface area with (the background, label 0, and
    /// the outside of a mesh count as a neighbour; ties go to the smaller
    /// label). 0 disables it; negative or NaN bounds are errors.
    double min_component_volume = 0.0;
    /// Images only: resolve voxels of one label that touch only along an edge
    /// or at a vertex (see clean_label_image for the rule).
    bool fix_diagonal_contacts = false;
};

/// One merged component.
struct ComponentChange {
    int round = 0;                 ///< clean-up round (components are recomputed between rounds)
    std::size_t first_element = 0; ///< 0-based index of its lowest tet (or voxel, x fastest)
    std::array<std::int64_t, 3> first_voxel{-1, -1, -1};  ///< images: (i, j, k) of that voxel
    Label from = 0, to = 0;        ///< original and new label (0: background / outside)
    std::size_t elements = 0;      ///< tets or voxels
    double volume = 0.0;
    double interface_area = 0.0;   ///< area shared with label `to`
    double boundary_area = 0.0;    ///< its whole boundary area
};

/// One voxel relabelled by the diagonal-contact rule.
struct VoxelRelabel {
    int round = 0;
    std::array<std::int64_t, 3> voxel{};
    Label from = 0, to = 0;
    Label contact_label = 0;       ///< the label whose diagonal contact this resolves
    std::string kind;              ///< "edge" or "vertex"
};

struct CleanupReport {
    std::string domain;            ///< "tets" or "voxels"
    double min_component_volume = 0.0;
    bool fix_diagonal_contacts = false;
    std::vector<ComponentChange> merged;
    std::vector<VoxelRelabel> relabelled_voxels;
    std::size_t diagonal_contacts_found = 0;      ///< contacts met (each resolved by one change)
    std::size_t diagonal_contacts_remaining = 0;  ///< left when the passes stopped (0 normally)
    std::size_t removed_tets = 0;  ///< tets merged into the outside of a mesh without background, deleted
    bool dropped_sections = false; ///< Triangles/Edges/Corners sections dropped (they named old interfaces)
    std::map<Label, double> volume_before, volume_after;  ///< per material (label > 0)
    TopologySignature signature_before, signature_after;

    bool changed() const { return !merged.empty() || !relabelled_voxels.empty(); }
};

/// Merges the small components of a tet mesh (see CleanupOptions), in rounds
/// until stable: in each round the components are computed, and those below
/// the bound are taken smallest first (ties: smaller label, then lower first
/// tet); one whose neighbourhood changed earlier in the round waits for the
/// next one, so the result equals merging one component at a time,
/// smallest first. Label-0 tets are never cleaned. A component merged into
/// the outside of a mesh that has no label-0 tet is deleted (unused vertices
/// removed); with label-0 tets it becomes background. The last material
/// component is never deleted. Fills the whole report, signatures and
/// per-material volumes included. Throws Error for a negative bound or a
/// non-conforming mesh.
CleanupReport remove_small_components(MeshData& mesh, const CleanupOptions& options);

/// Relabel, drop and background of NaiveMeshOptions applied to the voxel
/// values, background -> 0: the labels the naive mesh would give its tets.
LabelImage map_image_labels(const LabelImage& image, const NaiveMeshOptions& options);

/// Cleans a label image whose background is 0 (see map_image_labels), before
/// the naive mesh is made. In rounds until stable (at most 8): small
/// 6-connected islands (volume = voxels x voxel volume) merged as in
/// remove_small_components, by shared face area; then, with
/// fix_diagonal_contacts, diagonal contacts resolved by this rule:
///   * an edge contact is 4 voxels around a grid edge labelled a, x, a, y in
///     cyclic order with x, y != a; a vertex contact is a 2x2x2 block whose
///     only voxels of label a are two opposite corners;
///   * a material contact (a > 0) is CONNECTED: the bridging voxel (of x, y;
///     the one with more face neighbours of label a, then the lower index) is
///     relabelled a; for a vertex contact, the two voxels of the path between
///     the corners with most face neighbours of label a;
///   * a background contact (a = 0) is SEPARATED: one of its two background
///     voxels (the one with fewer background face neighbours, then the lower
///     index) takes the most frequent material label among its face
///     neighbours. This is the (26, 6) connectivity pair of digital topology:
///     materials are 26-connected, the background 6-connected;
///   * where two labels have an edge contact on the same edge (a checkerboard),
///     one change resolves both: the material beats the background, then the
///     label with fewer voxels in the image (thin structures such as vessels
///     stay connected), then the smaller label.
/// Components are computed inside the image box (its outside is no neighbour).
/// Fills merged, relabelled_voxels and the contact counts; signatures and
/// volumes are the caller's (see record_before_after). Throws Error for a
/// negative bound.
CleanupReport clean_label_image(LabelImage& image, const CleanupOptions& options);

/// Diagonal contacts (edge and vertex) of an image with background 0.
std::size_t count_diagonal_contacts(const LabelImage& image);

/// Volume of each material (label > 0) of a tet mesh.
std::map<Label, double> material_volumes(const MeshData& mesh);

/// Fills the report's signatures and volumes from the meshes before and after.
void record_before_after(CleanupReport& report, const MeshData& before, const MeshData& after);

nlohmann::json to_json(const CleanupReport& report);
/// A few lines for stderr: the totals, then up to `max_lines` changes.
std::string to_text(const CleanupReport& report, std::size_t max_lines = 20);

}  // namespace mavr
