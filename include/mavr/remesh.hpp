// The remesher (Faraj, Thiery, Boubekeur 2016): iterated split / collapse /
// flip / smooth driven by a target edge length (uniform or a sizing field),
// preserving the topology of every material, 2-junction, 1-junction and
// corner; then collapse+flip+smooth cycles (no splits) and sliver removal.
#pragma once

#include <mavr/features.hpp>
#include <mavr/mesh_data.hpp>

#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace mavr {

enum class ProjectionMode { Auto, Pss, Hpss, None };

/// Target edge length at a point (the paper's sizing field; section 4.7).
using SizingFunction = std::function<double(const Vec3&)>;

struct SizingSpec;  // mavr/sizing.hpp
struct SizingStats;

struct RemeshOptions {
    double target_edge_length = 0.0;  ///< uniform target l (used when no sizing function)
    /// When > 0, the uniform target is this times l_0, the mean edge length of
    /// the input's material interfaces (the paper's relative size s); computed
    /// on the mesh the remesher builds anyway.
    double relative_size = 0.0;
    SizingFunction sizing;            ///< spatially varying target; overrides the uniform one
    /// A sizing field to build in the preprocess (mavr/sizing.hpp) on the
    /// reference (or the input): distance field, user fields, gradation. Used
    /// when `sizing` is empty; its uniform base defaults to the uniform target.
    std::shared_ptr<const SizingSpec> sizing_spec;
    /// Sessions: the original input. When set, the MLS model of the
    /// interfaces, the 1-junction curves, l_0 (relative sizes) and the sizing
    /// field come from it instead of from `input` (a previous output), so a
    /// coarse-then-fine sequence recovers the original's detail. Must outlive
    /// the call.
    const MeshData* reference = nullptr;
    /// Split/collapse/flip/smooth iterations. Unset: 5, and with a sizing
    /// field built from `sizing_spec` whose sizes span l_min..l_max, ceil(log2
    /// (l_max / l_min)) more (remesher.cpp, default_iterations, says why).
    std::optional<int> iterations;
    int cycles = 3;                   ///< extra collapse+flip+smooth cycles (no splits)
    /// Quality bound (degrees): collapses and moves may lower the local minimum
    /// dihedral angle only while it stays above it.
    double min_angle = 25.0;
    /// Sliver removal works on every tet whose minimum dihedral angle is below
    /// this (degrees). It only ever improves tets, so it can aim above
    /// min_angle: measured on the shared inputs, 30 lifts the minimum by
    /// 1-9 degrees for a few tenths of a second.
    double sliver_angle = 30.0;
    bool sliver_removal = true;
    ProjectionMode projection = ProjectionMode::Auto;
    bool protect_boundaries = false;  ///< interfaces frozen, only volumes remeshed
    std::vector<Label> only_labels;   ///< remesh only these materials (empty: all)
    bool imaginary_layer = true;      ///< add the imaginary layer when the input lacks one
    std::ostream* progress = nullptr; ///< progress lines (phase, iteration, counts)
    /// Boundary creases and user features (issue 5). When active, the output
    /// also holds the preserved feature edges (MeshData::edges, one reference
    /// per polyline) and corners.
    FeatureOptions features;
};

struct RemeshPhaseStats {
    std::string phase;
    int iteration = 0;
    std::size_t splits = 0, collapses = 0, flips = 0, moves = 0;
    std::size_t tets = 0;
    double min_dihedral = 0.0;
    double seconds = 0.0;
    /// Seconds spent in each operation of the phase (split, collapse, flip, smooth).
    double split_seconds = 0.0, collapse_seconds = 0.0, flip_seconds = 0.0, smooth_seconds = 0.0;
};

/// One place where tets stayed under the minimum angle: the tets there that
/// share vertices.
struct LowQualityPlace {
    Vec3 center = Vec3::Zero();    ///< the mean of its tets' centroids
    std::size_t tets = 0;
    double min_dihedral = 180.0;   ///< degrees
    /// Its longest tet edge over the local target: under 1, the place's tets
    /// are smaller than the target asks (input features closer than it).
    double size = 0.0;
    /// Every vertex of its tets lies on an interface, a 1-junction or a
    /// corner: the input's feature complex fixes their shape.
    bool on_features = false;
};

/// The material tets left under the minimum angle after sliver removal, and
/// why (Faraj et al. 2016, section 6: input features smaller than the target
/// force small angles, because the feature complex is kept exactly).
struct LowQualitySummary {
    double threshold = 0.0;        ///< degrees (RemeshOptions::min_angle)
    std::size_t tets = 0;          ///< material tets under it
    std::size_t on_features = 0;   ///< of them, with every vertex on the feature complex
    std::size_t on_junctions = 0;  ///< of them, with every vertex on a 1-junction or a corner
    std::size_t not_remeshed = 0;  ///< of them, in materials left as they were (--labels)
    std::size_t places = 0;        ///< groups of such tets sharing vertices
    std::vector<LowQualityPlace> worst;  ///< the worst places first, at most kReported
    static constexpr std::size_t kReported = 10;
};

struct RemeshSummary {
    std::vector<RemeshPhaseStats> phases;
    std::size_t input_tets = 0, output_tets = 0;
    double target_edge_length = 0.0;  ///< the uniform target actually used
    std::string imaginary_layer;  ///< what happened to the imaginary layer
    std::string projection;       ///< which MLS projection was used
    std::string features;         ///< what the feature pre-process did (empty: none)
    SizingFunction sizing;        ///< the target actually used (uniform or field)
    std::shared_ptr<const SizingStats> sizing_stats;  ///< when a sizing field was built
    /// Why the loop's collapse attempts were refused, over the whole run
    /// (reason -> count; "none" counts the collapses done): shows what keeps
    /// short edges in the mesh.
    std::map<std::string, std::size_t> collapse_attempts;
    LowQualitySummary low_quality;
    /// Wall time of the preprocess (seconds): the imaginary layer, the sizing
    /// field, the features (creases, curves embedded, vertex kinds) and the
    /// models (junction curves, MLS samples and index); `total` also counts
    /// building the mesh's adjacency and the checks.
    struct PreprocessSeconds {
        double imaginary_layer = 0.0, sizing = 0.0, features = 0.0, models = 0.0, total = 0.0;
    } preprocess;
    double seconds = 0.0;
};

struct RemeshResult {
    MeshData mesh;                ///< material tets (+ background when asked)
    RemeshSummary summary;
    FeatureSet input_features;    ///< the input's feature polylines (detected creases + user curves)
};

struct RemeshOutputOptions {
    bool keep_imaginary = false;  ///< also return the label-0 tets
};

/// Remeshes `input`. Throws Error for impossible requests (no target, a
/// non-conforming input).
RemeshResult remesh(const MeshData& input, const RemeshOptions& options,
                    const RemeshOutputOptions& output = {});

/// Mean length of the edges of the input's boundary facets (between two
/// different labels, one of them a material; the outside of an image box does
/// not count): the paper's l_0 for relative sizes.
double mean_boundary_edge_length(const MeshData& mesh);

/// Throws the Error remesh() would for a uniform target `edge_length` the
/// machine cannot hold (more tets than 32-bit indices or its memory allow),
/// or for a mesh whose material tets are all flat: what a sequence of sizes
/// checks for its smallest before its first step.
void check_uniform_target(const MeshData& mesh, double edge_length);

}  // namespace mavr
