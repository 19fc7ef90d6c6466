// The remeshing driver (Faraj, Thiery, Boubekeur 2016, section 3.1):
//
//   preprocess  imaginary layer, closed complex, feature complex, MLS model
//   repeat      split long edges, collapse short edges, flip, smooth
//   then        cycles without splits (collapse short edges, flip, smooth),
//               sliver removal
//
// Thresholds are the paper's: split above 4/3 l, collapse below 4/5 l, with l
// the local target of each edge (uniform or from a sizing field).
#include "features/features.hpp"
#include "geometry/feature_curves.hpp"
#include "geometry/mls.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/tet_shape.hpp"
#include "ops/boundary_flip.hpp"
#include "ops/collapse.hpp"
#include "ops/flip.hpp"
#include "ops/smooth.hpp"
#include "ops/split.hpp"
#include "remesh/feature_complex.hpp"
#include "remesh/imaginary_layer.hpp"
#include "remesh/interface_fit.hpp"
#include "remesh/low_quality.hpp"
#include "remesh/models.hpp"
#include "remesh/sliver_removal.hpp"

#include <mavr/realloc_array.hpp>
#include <mavr/remesh.hpp>
#include <mavr/sizing.hpp>
#include <mavr/tet_mesh.hpp>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <ostream>
#include <queue>

namespace mavr {

namespace {

using Clock = std::chrono::steady_clock;

/// Session steps: the quality bound of the moves that bring a boundary
/// vertex found off the original's model back onto it, sin(10 degrees)
/// (ops::QualityBounds::restoring says why).
constexpr double kRestoringSine = 0.17364817766693033;

/// The run's progress lines (RemeshOptions::progress; none when null).
class Progress {
public:
    explicit Progress(std::ostream* out) : out_(out) {}
    template <class... Args> void line(fmt::format_string<Args...> f, Args&&... args) {
        if (out_) *out_ << fmt::format(f, std::forward<Args>(args)...) << '\n' << std::flush;
    }
private:
    std::ostream* out_;
};

/// How far a long pass is, said every kSeconds while it runs (the clock read
/// every 4096 steps): the first collapse pass over a whole label image's
/// naive mesh (liver_crop: 66M tets) runs for many minutes.
class PassTicker {
public:
    static constexpr double kSeconds = 30.0;
    PassTicker(Progress& progress, const TetMesh& mesh) : progress_(progress), mesh_(mesh) {}
    void start(const char* what) {
        what_ = what;
        steps_ = 0;
        last_ = Clock::now();
    }
    /// Step k of `of` (0: not known ahead), `done` operations made so far.
    void step(std::size_t k, std::size_t of, std::size_t done) {
        if ((++steps_ & 4095u) != 0) return;
        const auto now = Clock::now();
        if (std::chrono::duration<double>(now - last_).count() < kSeconds) return;
        last_ = now;
        if (of > 0) progress_.line("  ... {}: {} of {} candidates, {} made, {} tets", what_, k, of, done, mesh_.num_tets());
        else progress_.line("  ... {}: {} made, {} tets", what_, done, mesh_.num_tets());
    }

private:
    Progress& progress_;
    const TetMesh& mesh_;
    const char* what_ = "";
    std::size_t steps_ = 0;
    Clock::time_point last_;
};

/// The iterations of the loop when the caller sets none: the paper's 5, and
/// where a sizing field's sizes span a factor R, ceil(log2 R) more. Where the
/// field asks for edges R times longer than the input's, one iteration takes
/// an edge about a factor 2 of the way (a split halves, a collapse joins two),
/// so 5 iterations leave a graded mesh short of its sizes: quadDomainCube at
/// l_V = 8 l_B, 6094 tets after 5 (0.352 of the uniform run at l_B; 30% of
/// the edges out of range), 5683 after 8 (0.328). Uniform runs keep 5.
int default_iterations(double size_span) {
    constexpr int kPaperIterations = 5;
    if (!(size_span > 1.0)) return kPaperIterations;
    return kPaperIterations + static_cast<int>(std::ceil(std::log2(size_span) - 1e-9));
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct EdgeCandidate {
    double key;  // sort key (longest first for splits, shortest first for collapses)
    VertexId a, b;
    bool operator<(const EdgeCandidate& o) const { return std::tie(key, a, b) < std::tie(o.key, o.a, o.b); }
};


// ---- split -----------------------------------------------------------------
/// Splits the edges of material tets longer than 4/3 of their target, longest
/// (relative to the target) first; the imaginary region is not refined
/// (SplitOptions::require_material).
/// Renumbers the mesh in space-filling-curve order, and with it what the
/// driver keeps per vertex id (kinds, tagged feature edges, required
/// corners). Splits append their vertices and tets at the end of the arrays
/// and collapses leave holes, so after a pass neighbours in the mesh are far
/// apart in memory. Renumbered after each split pass: hand.mesh at 0.5x
/// (289k tets) 18.4 -> 14.4 s, t16 at 0.5x 13.8 -> 11.0 s; renumbered before
/// the split pass, iteration 1 was slower than without (its splits scatter).
void renumber_spatially(TetMesh& mesh, std::vector<VertexKind>& kinds, features::Prepared& features) {
    const std::vector<VertexId> map = mesh.renumber_spatially();
    std::vector<VertexKind> renumbered(mesh.vertex_capacity(), VertexKind::Corner);
    for (std::size_t v = 0; v < map.size() && v < kinds.size(); ++v)
        if (map[v].valid()) renumbered[map[v].index()] = kinds[v];
    kinds = std::move(renumbered);
    if (!features.tags.empty()) {
        EdgeTags tags;
        features.tags.for_each([&](VertexId a, VertexId b, std::int32_t id) { tags.set(map[a.index()], map[b.index()], id); });
        features.tags = std::move(tags);
    }
    for (VertexId& c : features.corners) c = map[c.index()];
}

std::size_t split_long_edges(ops::OpContext& ctx, const RemeshOptions& options, PassTicker& ticker) {
    TetMesh& mesh = ctx.mesh;
    auto ratio = [&](VertexId a, VertexId b) {
        const Vec3 &p = mesh.position(a), &q = mesh.position(b);
        return (p - q).norm() / ctx.target_at(p, q);
    };
    // Candidates: edges between two vertices of material tets (split_edge
    // refuses the imaginary chords among them).
    std::vector<bool> on_material(mesh.vertex_capacity(), false);
    mesh.for_each_tet([&](TetId t) {
        if (mesh.label(t) > 0)
            for (VertexId v : mesh.vertices(t)) on_material[v.index()] = true;
    });
    auto candidate = [&](VertexId a, VertexId b) {
        return on_material[a.index()] && on_material[b.index()] && ctx.too_long(mesh.position(a), mesh.position(b));
    };
    std::priority_queue<EdgeCandidate> queue;  // longest (relative to target) first
    mesh.for_each_edge([&](TetId, VertexId a, VertexId b) {
        if (candidate(a, b)) queue.push({ratio(a, b), a, b});
    });
    std::size_t splits = 0;
    std::vector<VertexId> ring;
    while (!queue.empty()) {
        const auto [key, a, b] = queue.top();
        queue.pop();
        ticker.step(0, 0, splits);
        if (!mesh.is_alive(a) || !mesh.is_alive(b)) continue;
        const TetId t = mesh.find_edge(a, b);
        if (!t.valid()) continue;
        VertexId m;
        if (ops::split_edge(ctx, a, b, t, {.protect_boundaries = options.protect_boundaries}, &m) !=
            ops::SplitFailure::None)
            continue;
        ++splits;
        // The new vertex lies on a material tet; its long edges are candidates too.
        if (on_material.size() <= m.index()) on_material.resize(mesh.vertex_capacity(), false);
        on_material[m.index()] = true;
        mesh.vertex_neighbors(m, ring);
        for (VertexId w : ring)
            if (candidate(m, w)) queue.push({ratio(m, w), std::min(m, w), std::max(m, w)});
    }
    return splits;
}

// ---- collapse --------------------------------------------------------------
/// Collapses the edges shorter than 4/5 of their target, shortest first;
/// edges made short by a collapse join the pass. Imaginary edges are collapsed
/// too (never split): coarsening must clear the small imaginary tets that the
/// layer has next to the boundary, or they block the boundary's collapses
/// (hand.mesh at 2x: min dihedral 14 without, 28 with).
std::size_t collapse_short_edges(ops::OpContext& ctx, std::map<std::string, std::size_t>& attempts, PassTicker& ticker) {
    TetMesh& mesh = ctx.mesh;
    auto candidate = [&](VertexId a, VertexId b) {
        return !mesh.is_dummy(a) && !mesh.is_dummy(b) && ctx.too_short(mesh.position(a), mesh.position(b));
    };
    // (ReallocArray: growing, they are never resident twice; a whole image's
    // naive mesh has tens of millions of them)
    ReallocArray<EdgeCandidate> edges;
    mesh.for_each_edge([&](TetId, VertexId a, VertexId b) {
        if (candidate(a, b))
            edges.push_back({(mesh.position(a) - mesh.position(b)).norm() / ctx.target_at(mesh.position(a), mesh.position(b)), a, b});
    });
    std::sort(edges.begin(), edges.end());  // shortest first
    // The edges a collapse made short, after the sorted ones, in the order
    // they came: 8 bytes each, not a candidate's 16 (coarsening liver_crop's
    // naive mesh appends 223M of them to its 79M sorted candidates).
    ReallocArray<std::array<VertexId, 2>> later;
    std::size_t collapses = 0;
    std::vector<VertexId> ring;
    auto attempt = [&](VertexId a, VertexId b) {
        if (!mesh.is_alive(a) || !mesh.is_alive(b)) return;
        if (!ctx.too_short(mesh.position(a), mesh.position(b))) return;
        VertexId survivor;
        const ops::CollapseFailure result = ops::collapse_edge(ctx, a, b, {}, &survivor);
        if (result == ops::CollapseFailure::NotAnEdge) return;
        ++attempts[ops::to_string(result)];
        if (result != ops::CollapseFailure::None) return;
        ++collapses;
        mesh.vertex_neighbors(survivor, ring);
        for (VertexId w : ring)
            if (candidate(survivor, w)) later.push_back({std::min(survivor, w), std::max(survivor, w)});
    };
    for (std::size_t k = 0; k < edges.size(); ++k) {
        ticker.step(k, edges.size() + later.size(), collapses);
        attempt(edges[k].a, edges[k].b);
    }
    const std::size_t sorted = edges.size();
    edges = ReallocArray<EdgeCandidate>();
    for (std::size_t k = 0; k < later.size(); ++k) {  // grows while it runs
        ticker.step(sorted + k, sorted + later.size(), collapses);
        attempt(later[k][0], later[k][1]);
    }
    return collapses;
}

// ---- flip ------------------------------------------------------------------
/// The edges of boundary facets whose two ends are surface vertices, once
/// each, in increasing (a, b) order: the only edges a valence flip may take
/// (every other one has no interface through it, or a feature vertex at an
/// end). A flip only ever turns such an edge into a new one, so the list
/// taken before the pass holds every edge of the mesh it may flip. From the
/// boundary facets instead of all the mesh's edges: t16 0.5x, the edge
/// listing took 2.6% of the run.
std::vector<std::array<VertexId, 2>> surface_interface_edges(const ops::OpContext& ctx) {
    const TetMesh& mesh = ctx.mesh;
    std::vector<std::array<VertexId, 2>> edges;
    mesh.for_each_face([&](TetId t, int i) {
        if (mesh.label(t) == mesh.label(mesh.neighbor(t, i))) return;
        const auto& f = kTetFace[i];
        for (int k = 0; k < 3; ++k) {
            VertexId a = mesh.vertex(t, f[k]), b = mesh.vertex(t, f[(k + 1) % 3]);
            if (ctx.kind(a) != VertexKind::Surface || ctx.kind(b) != VertexKind::Surface) continue;
            if (b < a) std::swap(a, b);
            edges.push_back({a, b});
        }
    });
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

/// Flips around every tet whose quality is below `threshold` (sine of the
/// minimum dihedral angle): edge removal of its edges, then 2-3 face flips.
std::size_t flip_pass(ops::OpContext& ctx, double threshold, const RemeshOptions& options) {
    TetMesh& mesh = ctx.mesh;
    std::size_t flips = 0;
    // Interface edges first: valence-improving flips (section 4.4).
    if (!options.protect_boundaries) {
        ops::SurfaceValences valences(mesh);
        for (const auto& [a, b] : surface_interface_edges(ctx)) {
            const TetId t = mesh.find_edge(a, b);
            if (t.valid() && ops::flip_boundary_edge(ctx, a, b, t, {.valences = &valences}) == ops::BoundaryFlipFailure::None) ++flips;
        }
    }
    std::vector<TetId> bad;
    mesh.for_each_tet([&](TetId t) {
        if (ctx.is_material(t) && min_sin_dihedral(mesh.corners(t)) < threshold) bad.push_back(t);
    });
    for (TetId t : bad) {
        if (!mesh.is_alive(t) || mesh.is_dummy(t)) continue;
        if (min_sin_dihedral(mesh.corners(t)) >= threshold) continue;
        bool done = false;
        for (const auto& e : kTetEdge) {
            const VertexId a = mesh.vertex(t, e[0]), b = mesh.vertex(t, e[1]);
            if (ops::remove_edge(ctx, a, b, t) == ops::FlipFailure::None) {
                done = true;
                break;
            }
        }
        for (int f = 0; f < 4 && !done; ++f)
            done = ops::flip_face(ctx, t, f) == ops::FlipFailure::None;
        for (const auto& e : kTetEdge) {  // an interface edge of t, flipped for quality (next to chains too)
            if (done || options.protect_boundaries) break;
            const VertexId a = mesh.vertex(t, e[0]), b = mesh.vertex(t, e[1]);
            if (ctx.kind(a) == VertexKind::Volume || ctx.kind(b) == VertexKind::Volume) continue;
            done = ops::flip_boundary_edge(ctx, a, b, t, {.quality_mode = true}) == ops::BoundaryFlipFailure::None;
        }
        flips += done ? 1 : 0;
    }
    return flips;
}

// ---- smooth ----------------------------------------------------------------
std::size_t smooth_pass(ops::OpContext& ctx, PassTicker& ticker) {
    TetMesh& mesh = ctx.mesh;
    std::size_t moves = 0;
    VertexStar scratch;
    // Feature vertices first, then surface, then volume (section 4.5).
    for (VertexKind kind : {VertexKind::Feature, VertexKind::Surface, VertexKind::Volume})
        mesh.for_each_vertex([&](VertexId v) {
            if (ctx.kind(v) == kind && ops::smooth_vertex(ctx, v, scratch) == ops::SmoothResult::Moved) ++moves;
            ticker.step(0, 0, moves);
        });
    return moves;
}

/// Refuses a target the machine cannot mesh: the tets it asks for, at least
/// the materials' volume over that of a regular tet of the local target (at
/// each input tet's centroid) and the interfaces' area over that of an
/// equilateral triangle of it (at each facet's centroid: a graded field's
/// small sizes are there), against the 32-bit tet index and the physical
/// memory at kBytesPerTet (measured peaks: 230-270 bytes per output tet on
/// tinyBoxt and hand at 0.5x). Without it, --size 1e-9 on a unit sphere split
/// until the machine ran out of memory.
void check_feasible(const TetMesh& mesh, const SizingFunction& target, std::optional<double> uniform) {
    constexpr double kBytesPerTet = 200.0;
    const double regular = 1.0 / (6.0 * std::sqrt(2.0));  // volume of the regular tet of edge 1
    const double equilateral = std::sqrt(3.0) / 4.0;       // area of the equilateral triangle of edge 1
    double volume_tets = 0.0, facet_tets = 0.0;
    mesh.for_each_tet([&](TetId t) {
        const Label label = mesh.label(t);
        if (label <= 0) return;
        const auto c = mesh.corners(t);
        const double volume = std::abs((c[1] - c[0]).dot((c[2] - c[0]).cross(c[3] - c[0]))) / 6.0;
        const double l = target((c[0] + c[1] + c[2] + c[3]) / 4.0);
        volume_tets += volume / (regular * l * l * l);
        for (int i = 0; i < 4; ++i) {
            const Label other = mesh.label(mesh.neighbor(t, i));
            if (other == label || (other > 0 && other < label)) continue;  // each interface facet once
            const Vec3 &a = c[kTetFace[i][0]], &b = c[kTetFace[i][1]], &d = c[kTetFace[i][2]];
            const double lf = target((a + b + d) / 3.0);
            facet_tets += 0.5 * (b - a).cross(d - a).norm() / (equilateral * lf * lf);
        }
    });
    if (!(volume_tets > 0.0))
        throw Error("remesh: the input's material tets have no volume (every one is flat): nothing to remesh");
    const double tets = std::max(volume_tets, facet_tets);
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    const double memory = pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
    const double index_limit = double(std::numeric_limits<std::uint32_t>::max() - 1);
    if (!(tets < index_limit) || (memory > 0 && !(tets * kBytesPerTet < memory)))
        throw Error(fmt::format("remesh: the target edge length{} asks for about {:.3g} tets (the materials' volume "
                                "over that of a regular tet of the target), needing about {:.3g} GiB; this machine "
                                "has {:.1f} GiB and a mesh at most {:.3g} tets: choose a larger size",
                                uniform ? fmt::format(" {:g}", *uniform) : std::string(" field"), tets,
                                tets * kBytesPerTet / double(1ull << 30), memory / double(1ull << 30), index_limit));
}

double min_dihedral(const TetMesh& mesh) {
    // A tet's smallest dihedral angle is below 70.53 degrees and its sine is
    // one of the six min_sin_dihedral takes the minimum of, so it is at least
    // asin(min_sin_dihedral): tets whose min sine reaches sin(m) cannot lower m
    // and need no angles (acos) computed.
    double m = 180.0, sin_m = 2.0;
    mesh.for_each_tet([&](TetId t) {
        if (mesh.label(t) <= 0) return;
        const auto c = mesh.corners(t);
        if (min_sin_dihedral(c) >= sin_m) return;
        m = std::min(m, min_dihedral_degrees(c[0], c[1], c[2], c[3]));
        sin_m = m < 90.0 ? std::sin(m * 3.14159265358979323846 / 180.0) : 2.0;
    });
    return m;
}

const char* projection_name(Projection p) {
    switch (p) {
        case Projection::Pss: return "PSS";
        case Projection::Hpss: return "Hermite PSS";
        case Projection::None: return "none";
        case Projection::Auto: break;
    }
    return "auto";
}

/// The feature pre-process of a run (issue 5) and what the output needs of it.
struct RunFeatures {
    features::Prepared prepared;
    FeatureOptions applied;      ///< the options used (sessions: the reference's creases as curves)
    FeatureSet reference;        ///< sessions: the reference's creases, at the reference's positions
    std::string summary;
    /// The output holds the preserved features when they were asked for, or
    /// when --features auto kept creases.
    bool exported() const { return applied.requested() || prepared.creases_kept; }
    /// The original's features: with a reference, its creases where they lie
    /// on it, and the user's curves; else the detected creases and curves.
    FeatureSet original() && {
        return reference.empty() ? std::move(prepared.input_features) : std::move(applied.curves);
    }
};

/// Creases label the imaginary tets, user polylines become tagged edges.
/// Sessions: the creases are detected on the reference and join the user's
/// curves; a previous output remeshed without features has lost them
/// (rounded corners far from the mesh), and the run then goes on without
/// them rather than failing.
RunFeatures prepare_run_features(TetMesh& mesh, const MeshData& data, const RemeshOptions& options,
                                 const SizingFunction& target, Progress& progress) {
    RunFeatures f{.prepared = {}, .applied = options.features, .reference = {}, .summary = {}};
    std::string note;
    if (options.reference && f.applied.detection != FeatureDetection::None) {
        features::Prepared creases = reference_creases(*options.reference, options.features, target);
        note = "reference: " + creases.summary;
        progress.line("features: {}", note);
        f.reference = std::move(creases.input_features);
        f.applied.detection = FeatureDetection::None;
    }
    if (!f.reference.empty()) {
        FeatureSet& curves = f.applied.curves;
        curves.source = curves.source.empty() ? "the reference's creases" : curves.source + " and the reference's creases";
        curves.polylines.insert(curves.polylines.end(), f.reference.polylines.begin(), f.reference.polylines.end());
        curves.corners.insert(curves.corners.end(), f.reference.corners.begin(), f.reference.corners.end());
        curves.corner_lines.resize(curves.corners.size(), 0);  // (0: no file line)
        TetMesh before = mesh;
        try {
            f.prepared = features::prepare_features(mesh, data, f.applied, target);
        } catch (const Error& e) {
            mesh = std::move(before);
            note += fmt::format("; not embedded, remeshed without them ({})", e.what());
            progress.line("features: the reference's creases cannot be embedded in this mesh ({}): remeshing without them",
                          e.what());
            f.reference = {};
            f.applied = options.features;
            f.applied.detection = FeatureDetection::None;
        }
    }
    if (f.reference.empty() && f.applied.active()) f.prepared = features::prepare_features(mesh, data, f.applied, target);
    if (f.applied.active()) progress.line("features: {}", f.prepared.summary);
    f.summary = f.applied.active() ? f.prepared.summary : std::string();
    if (!note.empty()) f.summary = note + (f.summary.empty() ? "" : "; " + f.summary);
    return f;
}

/// The segments of the polylines of a feature set.
std::vector<std::array<Vec3, 2>> polyline_segments(const FeatureSet& set) {
    std::vector<std::array<Vec3, 2>> segments;
    for (const FeaturePolyline& line : set.polylines)
        for (std::size_t k = 0; k + 1 < line.points.size(); ++k) segments.push_back({line.points[k], line.points[k + 1]});
    return segments;
}

/// l_0 for --size-rel (Table 3); a mesh without interfaces has none.
double relative_size_base(const TetMesh& mesh) {
    const double l0 = mean_interface_edge_length(mesh);
    if (!(l0 > 0)) throw Error("mesh has no boundary facet: cannot compute a relative size");
    return l0;
}

/// Corners closer to each other than the target (frozen curve points, user
/// corners, sharp turns) keep the edges between them, and a tet on such an
/// edge h whose other vertices are a target l away has a dihedral angle of
/// about 2 atan(h / 2l) there (frozen free curve on cgal_sphere at 2x: h =
/// 0.047, l = 0.2, 17 degrees). So the target is graded down towards every
/// such corner c: min(target, h_c + |p - c| / 2), h_c its distance to the
/// nearest other corner (a gradation of 1.5 around it).
SizingFunction graded_towards_corners(SizingFunction target, const TetMesh& mesh, const std::vector<VertexId>& corners) {
    constexpr double kSlope = 0.5;
    struct Cones {
        detail::PointGrid grid;
        std::vector<Vec3> apex;  // in grid order
        std::vector<double> size;
        double reach = 0;        // beyond it from its apex no cone is below the target
    };
    std::vector<Vec3> points;
    double widest = 0;
    for (VertexId c : corners) {
        points.push_back(mesh.position(c));
        widest = std::max(widest, target(points.back()));
    }
    detail::PointGrid all;
    const std::vector<std::uint32_t> order = all.build(points, widest);
    std::vector<Vec3> apex;
    std::vector<double> size;
    double reach = 0;
    for (std::uint32_t i : order) {
        const Vec3& p = points[i];
        const double local = target(p);
        double nearest = local;
        all.for_each_range(p - Vec3::Constant(local), p + Vec3::Constant(local), [&](std::uint32_t begin, std::uint32_t end) {
            for (std::uint32_t k = begin; k < end; ++k)
                if (const double d = (points[order[k]] - p).norm(); d > 0 && d < nearest) nearest = d;
        });
        if (nearest >= local) continue;
        apex.push_back(p);
        size.push_back(nearest);
        reach = std::max(reach, (local - nearest) / kSlope);
    }
    if (apex.empty()) return target;
    auto cones = std::make_shared<Cones>();
    const std::vector<std::uint32_t> cone_order = cones->grid.build(apex, reach);
    for (std::uint32_t i : cone_order) {
        cones->apex.push_back(apex[i]);
        cones->size.push_back(size[i]);
    }
    cones->reach = reach;
    return [target = std::move(target), cones](const Vec3& p) {
        double result = target(p);
        const Vec3 r = Vec3::Constant(cones->reach);
        cones->grid.for_each_range(p - r, p + r, [&](std::uint32_t begin, std::uint32_t end) {
            for (std::uint32_t k = begin; k < end; ++k)
                result = std::min(result, cones->size[k] + kSlope * (p - cones->apex[k]).norm());
        });
        return result;
    };
}

}  // namespace

double mean_boundary_edge_length(const MeshData& data) {
    return relative_size_base(TetMesh::from_mesh_data(data));
}

void check_uniform_target(const MeshData& data, double edge_length) {
    if (!(edge_length > 0))
        throw Error(fmt::format("remesh: the target edge length must be positive (got {})", edge_length));
    check_feasible(TetMesh::from_mesh_data(data), [edge_length](const Vec3&) { return edge_length; }, edge_length);
}

RemeshResult remesh(const MeshData& input, const RemeshOptions& options, const RemeshOutputOptions& output) {
    const auto t0 = Clock::now();
    if (!options.sizing && !options.sizing_spec && !(options.target_edge_length > 0) && !(options.relative_size > 0))
        throw Error(fmt::format("remesh: the target edge length must be positive (got {})", options.target_edge_length));
    if (options.iterations.value_or(0) < 0 || options.cycles < 0) throw Error("remesh: iterations and cycles must be >= 0");
    Progress progress(options.progress);
    RemeshResult result;
    RemeshSummary& summary = result.summary;
    summary.input_tets = input.tets.size();

    // Preprocess: imaginary layer, closed complex, feature complex, models.
    MeshData data = input;
    RemeshSummary::PreprocessSeconds& pre = summary.preprocess;
    if (options.imaginary_layer) {
        const auto start = Clock::now();
        const ImaginaryLayerResult layer = add_imaginary_layer(data);
        pre.imaginary_layer = seconds_since(start);
        summary.imaginary_layer = layer.already_present ? "present in the input (kept)"
                                  : layer.built ? fmt::format("built ({} tets)", layer.tets_added)
                                                : "not built: " + layer.message;
    } else {
        summary.imaginary_layer = "disabled";
    }
    TetMesh mesh = TetMesh::from_mesh_data(data);
    // Sessions: the models (MLS, curves, l_0, sizing) come from the original
    // input. l_0 and the sizing are computed before the features are prepared
    // (the embedded curves' vertices would shorten the edges l_0 averages, and
    // the short detected creases are dropped by the target).
    std::optional<TetMesh> reference_mesh;
    if (options.reference) reference_mesh.emplace(TetMesh::from_mesh_data(*options.reference));
    const TetMesh& model = reference_mesh ? *reference_mesh : mesh;
    const double uniform = options.relative_size > 0 ? options.relative_size * relative_size_base(model)
                                                     : options.target_edge_length;
    summary.target_edge_length = uniform;
    SizingFunction target = options.sizing;
    double size_span = 1.0;  // l_max / l_min of a sizing field built here
    if (!target && options.sizing_spec && options.sizing_spec->needs_grid()) {
        SizingSpec spec = *options.sizing_spec;
        if (!spec.has_distance() && !(spec.uniform > 0) && !(spec.uniform_rel > 0)) spec.uniform = uniform;
        const auto start = Clock::now();
        const SizingField field = SizingField::build(model, spec);
        pre.sizing = seconds_since(start);
        const SizingStats& s = field.stats();
        progress.line("sizing: {}x{}x{} grid, sizes [{:.4g}, {:.4g}]{}{}, {:.2f} s", s.nodes[0], s.nodes[1], s.nodes[2],
                      s.min_size, s.max_size,
                      spec.has_distance() ? fmt::format(", distance field l_B {:.4g} l_V {:.4g} from {} facets in {:.2f} s",
                                                        s.boundary, s.volume, s.interface_facets, s.distance_seconds)
                                          : std::string(),
                      s.gradation > 0 ? fmt::format(", gradation {:.3g}{}", s.gradation, spec.gradation ? "" : " (default)")
                                      : std::string(),
                      s.seconds);
        summary.sizing_stats = std::make_shared<SizingStats>(s);
        target = field.function();
        size_span = s.max_size / s.min_size;
    }
    std::optional<double> uniform_target;  // the same target everywhere (OpContext::size_at)
    if (!target) {
        if (!(uniform > 0)) throw Error(fmt::format("remesh: the target edge length must be positive (got {})", uniform));
        target = [uniform](const Vec3&) { return uniform; };
        uniform_target = uniform;
    }
    check_feasible(mesh, target, uniform_target);
    summary.sizing = target;
    // Features (issue 5): creases label the imaginary tets, user polylines become tagged edges.
    auto step_start = Clock::now();
    RunFeatures run_features = prepare_run_features(mesh, data, options, target, progress);
    data = {};  // the mesh holds it now: its memory back before the passes (the whole liver_crop: 1.6 GB)
    summary.features = run_features.summary;
    features::Prepared& feature_prep = run_features.prepared;
    std::vector<VertexKind> kinds = classify_all(mesh, &feature_prep.tags);
    features::apply_corners(feature_prep, kinds);
    if (!feature_prep.corners.empty()) {
        target = graded_towards_corners(std::move(target), mesh, feature_prep.corners);
        summary.sizing = target;
        uniform_target.reset();
    }
    if (options.protect_boundaries)
        for (auto& k : kinds)
            if (k != VertexKind::Volume) k = VertexKind::Corner;
    pre.features = seconds_since(step_start);
    step_start = Clock::now();
    FeatureCurves curves =
        reference_mesh ? reference_feature_curves(*reference_mesh, mesh, &feature_prep.tags, feature_prep.curve_geometry)
                       : feature_curves(mesh, &feature_prep.tags, feature_prep.curve_geometry);
    const MlsModel mls = [&] {
        const std::vector<std::array<Vec3, 2>> creases = curves.all_segments();
        const std::vector<std::array<Vec3, 2>> sharp = polyline_segments(run_features.applied.curves);
        const MlsOptions mls_options{.projection = options.projection, .creases = creases, .pss_creases = sharp};
        if (reference_mesh) return reference_mls(*reference_mesh, mesh, mls_options);
        std::vector<Vec3> points(mesh.vertex_capacity());
        for (std::size_t v = 0; v < points.size(); ++v) points[v] = mesh.position(VertexId(v));
        return MlsModel::build(points, boundary_facets(mesh), mls_options);
    }();
    summary.projection = projection_name(mls.projection());
    forget_staircase_tips(curves, mls);
    pre.models = seconds_since(step_start);
    pre.total = seconds_since(t0);
    {
        std::size_t count[4] = {0, 0, 0, 0};
        for (std::size_t v = 0; v < kinds.size(); ++v)
            if (mesh.is_alive(VertexId(v)) && !mesh.is_dummy(VertexId(v))) ++count[dimension(kinds[v])];
        progress.line("preprocess: {} tets, {} vertices (volume {}, surface {}, feature {}, corner {}), "
                      "imaginary layer {} in {:.3f} s, projection {} ({} samples), {} feature segments, {:.3f} s",
                      mesh.num_tets(), mesh.num_vertices() - 1, count[3], count[2], count[1], count[0],
                      summary.imaginary_layer, pre.imaginary_layer, summary.projection, mls.num_samples(), curves.num_segments(),
                      pre.total);
    }

    ops::OpContext ctx{.mesh = mesh,
                       .kinds = kinds,
                       .target = target,
                       .uniform_target = uniform_target,
                       .editable_label = {},
                       .mls = &mls,
                       .curves = &curves,
                       .quality = {.acceptable = std::sin(options.min_angle * 3.14159265358979323846 / 180.0),
                                   .restoring = options.reference ? std::optional(kRestoringSine) : std::nullopt},
                       .deviation = {},
                       .length_limits = {},
                       .tags = feature_prep.tags.empty() ? nullptr : &feature_prep.tags,
                       .scratch = {},
                       .plan = {},
                       .sample_scratch = {},
                       .patch_scratch = {}};
    // (DeviationBounds says why: voxel staircases, session steps)
    if (mls.projection() == Projection::Pss) ctx.deviation.collapse_input = std::nullopt;
    if (mls.projection() == Projection::Pss || options.reference) ctx.deviation.move = std::nullopt;
    if (options.reference) {
        ctx.deviation.collapse = std::nullopt;
        // No deviation bound then holds the interfaces near the previous
        // output: their collapses keep the paper's 4/3 (CollapseLengthLimits).
        ctx.length_limits.surface = ctx.length_limits.feature;
    }
    if (!options.only_labels.empty()) {
        std::vector<Label> selected = options.only_labels;
        std::sort(selected.begin(), selected.end());
        ctx.editable_label = [selected](Label l) { return l <= 0 || std::binary_search(selected.begin(), selected.end(), l); };
    }

    // Runs one operation pass and adds its wall time to `seconds`; a pass of
    // more than a few seconds (the first passes of a fine run) says so when
    // it ends, so that a long iteration is not silent until its line.
    constexpr double kLongPass = 5.0;
    PassTicker ticker(progress, mesh);
    auto timed = [&](double& seconds, const char* what, auto&& pass) {
        ticker.start(what);
        const auto start = Clock::now();
        const std::size_t count = pass();
        const double took = seconds_since(start);
        seconds += took;
        if (took >= kLongPass) progress.line("  ... {} {}, {} tets, {:.2f} s", count, what, mesh.num_tets(), took);
        return count;
    };
    auto record = [&](RemeshPhaseStats s, Clock::time_point start) {
        s.tets = mesh.num_tets();
        s.min_dihedral = min_dihedral(mesh);
        s.seconds = seconds_since(start);
        progress.line("{} {}: split {}, collapse {}, flip {}, smooth {}; {} tets, min dihedral {:.2f}, {:.2f} s",
                      s.phase, s.iteration, s.splits, s.collapses, s.flips, s.moves, s.tets, s.min_dihedral, s.seconds);
        summary.phases.push_back(std::move(s));
    };

    // The loop (section 3.1).
    constexpr double kFlipThreshold = 0.5;  // sin(30 deg): tets worth flipping around
    const int iterations = options.iterations.value_or(default_iterations(size_span));
    for (int it = 1; it <= iterations; ++it) {
        const auto start = Clock::now();
        RemeshPhaseStats s{.phase = "iteration", .iteration = it};
        s.splits = timed(s.split_seconds, "splits", [&] {
            const std::size_t n = split_long_edges(ctx, options, ticker);
            renumber_spatially(mesh, kinds, feature_prep);  // after the splits: their new vertices are scattered
            return n;
        });
        s.collapses = timed(s.collapse_seconds, "collapses", [&] { return collapse_short_edges(ctx, summary.collapse_attempts, ticker); });
        s.flips = timed(s.flip_seconds, "flips", [&] { return flip_pass(ctx, kFlipThreshold, options); });
        s.moves = timed(s.smooth_seconds, "moves", [&] { return smooth_pass(ctx, ticker) + fit_interfaces_to_samples(ctx); });
        record(std::move(s), start);
    }
    // The cycles flip and smooth, and also collapse the edges still under
    // 4/5 l (nothing is split any more, and test 2 keeps every new edge within
    // the collapse limit): the fifth iteration's splits of edges just over
    // 4/3 l leave halves of 2/3 l that only a collapse removes. Measured
    // against flip+smooth cycles: edges within [4/5, 4/3] l +0.6 to +1.8
    // points (t16 1x 87.2 -> 88.7%, hand 1x 88.8 -> 89.7, t16 2x 84.0 ->
    // 85.8, tinyBoxt 2x 85.4 -> 87.0), the same minimum angles (30.0) and
    // interface Hausdorff distances, about the same time.
    for (int c = 1; c <= options.cycles; ++c) {
        const auto start = Clock::now();
        RemeshPhaseStats s{.phase = "cycle", .iteration = c};
        s.collapses = timed(s.collapse_seconds, "collapses", [&] { return collapse_short_edges(ctx, summary.collapse_attempts, ticker); });
        s.flips = timed(s.flip_seconds, "flips", [&] { return flip_pass(ctx, kFlipThreshold, options); });
        s.moves = timed(s.smooth_seconds, "moves", [&] { return smooth_pass(ctx, ticker) + fit_interfaces_to_samples(ctx); });
        record(std::move(s), start);
    }
    if (options.sliver_removal) {
        const auto start = Clock::now();
        const SliverStats st = remove_slivers(ctx, {.min_angle_degrees = std::max(options.sliver_angle, options.min_angle),
                                                        .boundary_flips = !options.protect_boundaries});
        record({.phase = "slivers", .iteration = st.rounds, .splits = st.splits, .collapses = st.collapses,
                .flips = st.flips, .moves = st.moves},
               start);
    }

    summary.low_quality = find_low_quality(ctx, options.min_angle);
    progress.line("{}", describe(summary.low_quality));

    // (to_mesh_data numbers densely; the feature export below needs the
    // remesher's vertex ids)
    std::vector<std::uint32_t> vertex_map;
    result.mesh = mesh.to_mesh_data({.keep_background = output.keep_imaginary, .vertex_map = &vertex_map});
    if (run_features.exported()) {
        features::export_features(mesh, kinds, feature_prep.tags, feature_prep.corners, vertex_map, result.mesh);
        result.input_features = std::move(run_features).original();
    }
    summary.output_tets = result.mesh.tets.size();
    summary.seconds = seconds_since(t0);
    progress.line("done: {} -> {} tets in {:.2f} s", summary.input_tets, summary.output_tets, summary.seconds);
    return result;
}

}  // namespace mavr
