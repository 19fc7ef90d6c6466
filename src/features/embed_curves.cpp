// Free user feature polylines (issue 5; Faraj et al. 2016, section 4.8,
// Table 2): a polyline of --feature-curves whose points lie anywhere on an
// interface (a 2-junction or the outer boundary), not necessarily at vertices
// and not joined by mesh edges, becomes a chain of mesh edges that the
// remesher tags as a 1-junction of its own.
//
// Approach, and why:
//  1. Snap every point. A point within 1e-6 of the diagonal of a vertex is
//     that vertex (the exact behaviour for vertex-following files). Otherwise
//     it must lie on (or near: a quarter of the facet's longest edge, the sag
//     of a curve drawn on the smooth surface the facets approximate) an
//     interface facet, found with a facet grid; the point becomes a vertex by
//     a stellar split of that facet, or of its edge when the closest point is
//     within 1e-3 of the facet size of the edge (no needle triangles), with
//     the local operation of src/ops/insert_point.cpp. The vertex goes at the
//     user's point exactly when every tet stays positively oriented (exact
//     orient3d), else half-way to or at the point's projection onto the facet
//     or edge (a point off the facets next to a flat tet), which is counted
//     and reported: with --freeze-feature-vertices the user's
//     points are corners kept where they were put. A point whose projection
//     is within kSnapFraction (0.2) of a facet edge from a facet vertex on
//     one interface (no tag, no other user point) moves that vertex onto it
//     instead (at the point, else half-way, else the projection, every tet
//     positive): a new vertex a few thousandths of an edge from an input
//     vertex is a sliver cluster no collapse clears (measured: free curve on
//     cgal_sphere at 2x, min dihedral 2.9 degrees). Splitting the mesh keeps
//     every label, so the topology is unchanged; snapping to a far vertex or
//     moving vertices instead would distort the surface or need a search for
//     a valid position.
//  2. Join consecutive snapped vertices by a mesh edge when one exists on the
//     interface (or when they are not both on one: a polyline through the
//     volume must follow edges, as before). Otherwise cut the surface along
//     the segment: walk from facet to facet in the plane through the segment
//     and the surface normal, inserting a vertex (edge split) where the plane
//     crosses a facet edge, so the chain lies on the user's curve (projected
//     onto the facets), or, where the crossing is within kSnapFraction of the
//     edge from an end that can be moved onto the segment (same conditions),
//     that end moved there; consecutive vertices of the walk share a facet, so the
//     splits always leave an edge between them. Where the walk cannot go on
//     (no forward crossing near the segment, another polyline's edge, an
//     insertion that would invert a tet) the rest is the shortest path in the
//     graph of interface facet edges weighted by length plus twice the mean
//     distance of the edge's ends to the segment (Dijkstra, ties broken by
//     vertex id), which exists wherever the surface is connected. Both avoid
//     the polyline's own vertices and tagged or already used edges, so each
//     chain is simple and no edge belongs to two polylines (two polylines
//     cross at a vertex).
//  3. The chain's extra vertices (crossings, shortest-path vertices) are then
//     moved to their closest point on the user's segment, each as far as
//     every tet stays positive (exact orientation; halved up to three times):
//     the remesher's quality-gated smoothing alone would leave a path vertex
//     about an edge length off. The remesher's
//     curve model is the user's polyline itself (Prepared::curve_geometry):
//     smoothing and splits keep the chain on it, as for any 1-junction.
#include "geometry/closest_point.hpp"
#include "features/features.hpp"
#include "ops/insert_point.hpp"

#include <mavr/predicates.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <unordered_map>
#include <unordered_set>

namespace mavr::features {

namespace {

using Edge = std::array<VertexId, 2>;
using Cell = std::array<std::int64_t, 3>;

// A new vertex closer than this fraction of an edge to an existing vertex
// would leave a sliver cluster: the existing vertex is used (and moved) instead.
constexpr double kSnapFraction = 0.2;

std::uint64_t cell_key(const Cell& c) {
    return static_cast<std::uint64_t>(c[0]) * 73856093u ^ static_cast<std::uint64_t>(c[1]) * 19349663u ^
           static_cast<std::uint64_t>(c[2]) * 83492791u;
}
Cell cell_of(const Vec3& p, double size) {
    return {static_cast<std::int64_t>(std::floor(p.x() / size)), static_cast<std::int64_t>(std::floor(p.y() / size)),
            static_cast<std::int64_t>(std::floor(p.z() / size))};
}
std::uint64_t edge_key(VertexId a, VertexId b) {
    std::uint64_t x = a.value, y = b.value;
    if (y < x) std::swap(x, y);
    return x << 32 | y;
}

// A face between a material tet and a tet of another label.
bool is_interface(const TetMesh& mesh, TetId t, int i) {
    const Label a = mesh.label(t), b = mesh.label(mesh.neighbor(t, i));
    return a != b && (is_material_label(a) || is_material_label(b));
}

double distance_to_segment(const Vec3& x, const Vec3& p, const Vec3& q) { return (closest_on_segment(x, p, q) - x).norm(); }


// Vertices by position (a hash grid with cells of the tolerance), kept up to
// date as vertices are inserted.
class VertexLocator {
public:
    VertexLocator(const TetMesh& mesh, double tolerance) : mesh_(mesh), cell_(std::max(tolerance, 1e-300)), tol_(tolerance) {
        mesh.for_each_vertex([&](VertexId v) {
            if (!mesh.is_dummy(v)) add(v);
        });
    }
    void add(VertexId v) { grid_[cell_key(cell_of(mesh_.position(v), cell_))].push_back(v); }
    /// The nearest vertex within the tolerance (invalid if none; ties: lowest id).
    VertexId find(const Vec3& p) const {
        const Cell c = cell_of(p, cell_);
        VertexId best;
        double best_d = tol_;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto it = grid_.find(cell_key({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == grid_.end()) continue;
                    for (VertexId v : it->second) {
                        const double d = (mesh_.position(v) - p).norm();
                        if (d <= best_d && (!best.valid() || d < best_d || v < best)) {
                            best_d = d;
                            best = v;
                        }
                    }
                }
        return best;
    }

private:
    const TetMesh& mesh_;
    double cell_, tol_;
    std::unordered_map<std::uint64_t, std::vector<VertexId>> grid_;
};

// The interface facets in a uniform grid (each facet in every cell its
// bounding box touches). Entries go stale when a facet is split: a facet is
// recorded with its vertices and checked on use; new facets are added.
class FacetLocator {
public:
    struct Hit {
        TetId tet;
        int face = -1;
        Vec3 closest;
        double distance = std::numeric_limits<double>::infinity();
    };

    explicit FacetLocator(const TetMesh& mesh) : mesh_(mesh) {
        double total = 0;
        std::size_t n = 0;
        mesh.for_each_face([&](TetId t, int i) {
            if (!is_interface(mesh, t, i)) return;
            const auto v = face_vertices(t, i);
            for (int k = 0; k < 3; ++k) total += (mesh.position(v[k]) - mesh.position(v[(k + 1) % 3])).norm();
            n += 3;
        });
        cell_ = n > 0 ? 2.0 * total / static_cast<double>(n) : 1.0;
        mesh.for_each_face([&](TetId t, int i) {
            if (is_interface(mesh, t, i)) add(t, i);
        });
    }
    bool empty() const { return facets_.empty(); }

    /// Registers the interface faces around a new vertex.
    void add_around(VertexId v) {
        std::vector<TetId> ball;
        mesh_.vertex_ball(v, ball);
        for (TetId t : ball)
            for (int i = 0; i < 4; ++i)
                if (mesh_.vertex(t, i) != v && t < mesh_.neighbor(t, i) && is_interface(mesh_, t, i)) add(t, i);
    }

    /// The nearest current interface facet to p.
    Hit nearest(const Vec3& p) const {
        Hit best;
        const Cell c = cell_of(p, cell_);
        constexpr int kRings = 4;
        for (int r = 0; r <= kRings; ++r) {
            for (std::int64_t dx = -r; dx <= r; ++dx)
                for (std::int64_t dy = -r; dy <= r; ++dy)
                    for (std::int64_t dz = -r; dz <= r; ++dz) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
                        const auto it = grid_.find(cell_key({c[0] + dx, c[1] + dy, c[2] + dz}));
                        if (it != grid_.end())
                            for (std::uint32_t f : it->second) consider(f, p, best);
                    }
            if (best.distance <= r * cell_) return best;
        }
        for (std::uint32_t f = 0; f < facets_.size(); ++f) consider(f, p, best);  // far from every facet
        return best;
    }

private:
    struct Facet {
        TetId tet;
        int face;
        std::array<VertexId, 3> v;  // sorted
    };
    std::array<VertexId, 3> face_vertices(TetId t, int i) const {
        return {mesh_.vertex(t, kTetFace[i][0]), mesh_.vertex(t, kTetFace[i][1]), mesh_.vertex(t, kTetFace[i][2])};
    }
    void add(TetId t, int i) {
        auto v = face_vertices(t, i);
        std::sort(v.begin(), v.end());
        const auto f = static_cast<std::uint32_t>(facets_.size());
        facets_.push_back({t, i, v});
        Vec3 lo = mesh_.position(v[0]), hi = lo;
        for (VertexId w : v) {
            lo = lo.cwiseMin(mesh_.position(w));
            hi = hi.cwiseMax(mesh_.position(w));
        }
        const Cell a = cell_of(lo, cell_), b = cell_of(hi, cell_);
        for (auto x = a[0]; x <= b[0]; ++x)
            for (auto y = a[1]; y <= b[1]; ++y)
                for (auto z = a[2]; z <= b[2]; ++z) grid_[cell_key({x, y, z})].push_back(f);
    }
    void consider(std::uint32_t f, const Vec3& p, Hit& best) const {
        const Facet& r = facets_[f];
        if (!mesh_.is_alive(r.tet)) return;
        auto v = face_vertices(r.tet, r.face);
        std::sort(v.begin(), v.end());
        if (v != r.v || !is_interface(mesh_, r.tet, r.face)) return;  // split since
        const Vec3 c = closest_on_triangle(p, mesh_.position(v[0]), mesh_.position(v[1]), mesh_.position(v[2]));
        const double d = (c - p).norm();
        if (d < best.distance) best = {r.tet, r.face, c, d};
    }
    const TetMesh& mesh_;
    double cell_ = 1.0;
    std::vector<Facet> facets_;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid_;
};

double diagonal(const TetMesh& mesh) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    mesh.for_each_vertex([&](VertexId v) {
        if (mesh.is_dummy(v)) return;
        lo = lo.cwiseMin(mesh.position(v));
        hi = hi.cwiseMax(mesh.position(v));
    });
    return (hi - lo).norm();
}

std::string where(const std::string& src, std::size_t line) {
    return line ? fmt::format("{}:{}", src, line) : src;
}

class Embedder {
public:
    Embedder(TetMesh& mesh, const FeatureSet& set, EdgeTags& tags)
        : mesh_(mesh), tags_(tags), src_(set.source.empty() ? std::string("feature curves") : set.source),
          tol_(1e-6 * diagonal(mesh)), vertices_(mesh, tol_), facets_(mesh) {}

    /// The vertex at p: an existing one within the tolerance, else a new one
    /// inserted on the interface facet or edge p lies on.
    VertexId snap(const Vec3& p, const std::string& what, std::size_t line, EmbeddedPolylines& out) {
        if (const VertexId v = vertices_.find(p); v.valid()) return pin(v);
        const auto hit = facets_.nearest(p);
        const std::string at = fmt::format("{}: {} ({} {} {})", where(src_, line), what, p.x(), p.y(), p.z());
        if (!hit.tet.valid())
            throw Error(fmt::format("{} is not a vertex of the mesh (tolerance {:g}) and the mesh has no interface "
                                    "facet to put it on",
                                    at, tol_));
        std::array<VertexId, 3> f;
        for (int k = 0; k < 3; ++k) f[k] = mesh_.vertex(hit.tet, kTetFace[hit.face][k]);
        double longest = 0;
        for (int k = 0; k < 3; ++k) longest = std::max(longest, (mesh_.position(f[k]) - mesh_.position(f[(k + 1) % 3])).norm());
        const double far = std::max(tol_, 0.25 * longest);
        if (hit.distance > far)
            throw Error(fmt::format("{} is not on an interface or the outer boundary: it is {:g} from the nearest "
                                    "boundary facet (at most {:g}, a quarter of that facet's longest edge, is "
                                    "accepted); a free feature point must lie on a surface, a point in a volume "
                                    "must be a mesh vertex (within {:g})",
                                    at, hit.distance, far, tol_));
        for (VertexId v : f)
            if ((mesh_.position(v) - hit.closest).norm() <= tol_) return pin(v);
        if (const VertexId v = snap_to_vertex(f, p, hit.closest, out); v.valid()) return pin(v);
        // the closest edge of the facet, if the closest point is (nearly) on it
        int edge = -1;
        double edge_d = std::max(tol_, 1e-3 * longest);
        for (int k = 0; k < 3; ++k) {
            const double d = distance_to_segment(hit.closest, mesh_.position(f[k]), mesh_.position(f[(k + 1) % 3]));
            if (d <= edge_d) {
                edge_d = d;
                edge = k;
            }
        }
        VertexId created;
        ops::InsertResult r;
        if (edge >= 0) {
            const VertexId a = f[edge], b = f[(edge + 1) % 3];
            r = ops::insert_on_edge(mesh_, a, b, hit.tet, p, closest_on_segment(p, mesh_.position(a), mesh_.position(b)),
                                    &tags_, &created);
            ++out.on_edges;
        } else {
            r = ops::insert_on_face(mesh_, hit.tet, hit.face, p, hit.closest, &created);
            ++out.on_faces;
        }
        if (r == ops::InsertResult::Inverted)
            throw Error(fmt::format("{} cannot be inserted on the {} it lies on: every position would invert a tet", at,
                                    edge >= 0 ? "edge" : "facet"));
        if (r == ops::InsertResult::AtFallback) {
            ++out.projected;
            out.projected_distance = std::max(out.projected_distance, (mesh_.position(created) - p).norm());
        }
        vertices_.add(created);
        facets_.add_around(created);
        return pin(created);
    }

    void embed(const FeatureSet& set, double turn_angle, EmbeddedPolylines& out) {
        Label next_ref = std::numeric_limits<Label>::max() / 2;  // one reference per file polyline
        std::vector<std::vector<VertexId>> snapped;
        for (const auto& pl : set.polylines) {
            std::vector<VertexId> s;
            for (std::size_t k = 0; k < pl.points.size(); ++k)
                s.push_back(snap(pl.points[k], fmt::format("point {}", k + 1), pl.line ? pl.line + 1 + k : 0, out));
            snapped.push_back(std::move(s));
        }
        for (std::size_t i = 0; i < set.corners.size(); ++i)
            out.corners.push_back(snap(set.corners[i], "corner", i < set.corner_lines.size() ? set.corner_lines[i] : 0, out));
        build_graph();
        const double limit = std::cos(turn_angle * 3.14159265358979323846 / 180.0);
        for (std::size_t c = 0; c < set.polylines.size(); ++c) {
            const FeaturePolyline& pl = set.polylines[c];
            const std::vector<VertexId>& s = snapped[c];
            const Label ref = ++next_ref;
            out.geometry[ref] = pl.points;
            out.points.insert(out.points.end(), s.begin(), s.end());
            std::unordered_set<VertexId> used(s.begin(), s.end());  // the polyline's own vertices
            for (std::size_t k = 0; k + 1 < s.size(); ++k) {
                if (s[k] == s[k + 1]) continue;
                const std::size_t line = pl.line ? pl.line + 2 + k : 0;
                const auto path = join(s[k], s[k + 1], pl.points[k], pl.points[k + 1], used, out);
                if (path.empty())
                    throw Error(fmt::format("{}: points {} and {} are not joined by a mesh edge and no path of "
                                            "interface edges joins them (both must lie on one connected surface; "
                                            "the polyline may not cross itself)",
                                            where(src_, line), k + 1, k + 2));
                for (std::size_t e = 0; e + 1 < path.size(); ++e) {
                    out.edges.push_back({path[e], path[e + 1]});
                    out.refs.push_back(ref);
                    used_edges_.insert(edge_key(path[e], path[e + 1]));
                    used.insert(path[e + 1]);
                    if (e + 2 < path.size())  // an extra vertex: its place on the segment
                        targets_.push_back({path[e + 1], closest_on_segment(mesh_.position(path[e + 1]), pl.points[k],
                                                                            pl.points[k + 1])});
                }
                out.path_edges += path.size() - 1;
            }
            // sharp turns of the user's polyline (not of the chain, whose
            // zigzag along the mesh edges is no feature)
            const bool closed = s.size() > 3 && s.front() == s.back();
            const std::size_t n = closed ? s.size() - 1 : s.size();
            for (std::size_t k = closed ? 0 : 1; k + (closed ? 0 : 1) < n; ++k) {
                const Vec3 u = pl.points[k] - pl.points[(k + n - 1) % n], w = pl.points[(k + 1) % n] - pl.points[k];
                if (u.norm() > 0 && w.norm() > 0 && u.dot(w) < limit * u.norm() * w.norm()) out.turns.push_back(s[k]);
            }
        }
    }

    /// Moves the chains' extra vertices towards their place on the user's
    /// segments, as far as every tet stays positive (the remesher's smoothing
    /// would refuse most of these moves for quality, leaving the chain an
    /// edge length off the curve). Only vertices of one chain, with exactly
    /// two labels around and no crease tag, move: junctions stay in place.
    void move_onto_curves(EmbeddedPolylines& out) {
        std::unordered_map<VertexId, int> count;
        for (const auto& [v, x] : targets_) ++count[v];
        std::vector<TetId> ball;
        std::vector<Label> labels;
        std::vector<VertexId> ring;
        for (const auto& [v, x] : targets_) {
            if (count[v] != 1) continue;
            mesh_.vertex_labels(v, labels);
            if (labels.size() != 2) continue;
            mesh_.vertex_neighbors(v, ring);
            if (std::any_of(ring.begin(), ring.end(), [&](VertexId w) { return tags_.get(v, w) != 0; })) continue;
            mesh_.vertex_ball(v, ball);
            const Vec3 from = mesh_.position(v);
            for (double lambda = 1.0; lambda > 0.1; lambda *= 0.5) {
                mesh_.set_position(v, from + lambda * (x - from));
                if (std::all_of(ball.begin(), ball.end(), [&](TetId t) {
                        if (mesh_.is_dummy(t)) return true;
                        const auto c = mesh_.corners(t);
                        return orient3d(c[0], c[1], c[2], c[3]) > 0;
                    })) {
                    ++out.moved;
                    out.left_distance = std::max(out.left_distance, (mesh_.position(v) - x).norm());
                    break;
                }
                mesh_.set_position(v, from);
            }
            if (mesh_.position(v) == from) out.left_distance = std::max(out.left_distance, (from - x).norm());
        }
    }

private:
    VertexId pin(VertexId v) {
        pinned_.insert(v);
        return v;
    }

    // A vertex of facet f within kSnapFraction of its shortest facet edge
    // from the point's projection `closest`, moved to the user's point p
    // (else half-way to or onto `closest`) while every tet stays positive:
    // inserting next to it would leave a sliver cluster (a vertex a few
    // thousandths of an edge from another) that no collapse clears. Only a
    // vertex on one interface (two labels), with no tagged edge and not
    // already some user point, moves; invalid if none.
    VertexId snap_to_vertex(const std::array<VertexId, 3>& f, const Vec3& p, const Vec3& closest, EmbeddedPolylines& out) {
        VertexId best;
        double best_d = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k) {
            const VertexId v = f[k];
            const Vec3& x = mesh_.position(v);
            const double shortest = std::min((mesh_.position(f[(k + 1) % 3]) - x).norm(), (mesh_.position(f[(k + 2) % 3]) - x).norm());
            const double d = (x - closest).norm();
            if (d <= kSnapFraction * shortest && d < best_d && movable(v)) {
                best = v;
                best_d = d;
            }
        }
        if (!best.valid()) return {};
        const Vec3 from = mesh_.position(best);
        for (const Vec3& x : {p, Vec3(0.5 * (p + closest)), closest})
            if (move_if_positive(best, from, x)) {
                if (x != p) {
                    ++out.projected;
                    out.projected_distance = std::max(out.projected_distance, (x - p).norm());
                }
                ++out.snapped;
                vertices_.add(best);  // at its new cell (the old entry is checked by distance)
                facets_.add_around(best);
                return best;
            }
        return {};
    }

    bool movable(VertexId v) const {
        if (pinned_.count(v)) return false;
        std::vector<Label> labels;
        mesh_.vertex_labels(v, labels);
        if (labels.size() != 2) return false;
        std::vector<VertexId> ring;
        mesh_.vertex_neighbors(v, ring);
        return std::none_of(ring.begin(), ring.end(), [&](VertexId w) { return tags_.get(v, w) != 0; });
    }

    // Puts v at x if every non-dummy tet of its ball stays positively
    // oriented (exact), else back at `from`.
    bool move_if_positive(VertexId v, const Vec3& from, const Vec3& x) {
        std::vector<TetId> ball;
        mesh_.vertex_ball(v, ball);
        mesh_.set_position(v, x);
        if (std::all_of(ball.begin(), ball.end(), [&](TetId t) {
                if (mesh_.is_dummy(t)) return true;
                const auto c = mesh_.corners(t);
                return orient3d(c[0], c[1], c[2], c[3]) > 0;
            }))
            return true;
        mesh_.set_position(v, from);
        return false;
    }

    // The graph of the interface facets' edges.
    void build_graph() {
        adjacency_.assign(mesh_.vertex_capacity(), {});
        mesh_.for_each_face([&](TetId t, int i) {
            if (!is_interface(mesh_, t, i)) return;
            for (int k = 0; k < 3; ++k) {
                const VertexId a = mesh_.vertex(t, kTetFace[i][k]), b = mesh_.vertex(t, kTetFace[i][(k + 1) % 3]);
                adjacency_[a.index()].push_back(b);
                adjacency_[b.index()].push_back(a);
            }
        });
        for (auto& list : adjacency_) {
            std::sort(list.begin(), list.end());
            list.erase(std::unique(list.begin(), list.end()), list.end());
        }
    }
    bool on_interface(VertexId v) const { return !adjacency_[v.index()].empty(); }
    bool interface_edge(VertexId a, VertexId b) const {
        const auto& l = adjacency_[a.index()];
        return std::binary_search(l.begin(), l.end(), b);
    }
    bool free_edge(VertexId a, VertexId b) const { return !tags_.get(a, b) && !used_edges_.count(edge_key(a, b)); }

    // Vertices from a to b: the mesh edge (a, b), else the cut of the
    // surface along segment (p, q), else (from where the cut stopped) the
    // shortest path of interface edges near the segment; `used` (but b) is
    // avoided.
    std::vector<VertexId> join(VertexId a, VertexId b, const Vec3& p, const Vec3& q,
                               const std::unordered_set<VertexId>& used, EmbeddedPolylines& out) {
        if (mesh_.find_edge(a, b).valid() && (interface_edge(a, b) || !on_interface(a) || !on_interface(b)))
            return {a, b};
        if (!on_interface(a) || !on_interface(b)) return {};
        std::vector<VertexId> path = cut(a, b, p, q, used, out);
        if (path.back() == b) return path;
        ++out.cut_fallbacks;
        std::unordered_set<VertexId> avoid = used;
        avoid.insert(path.begin(), path.end());
        const auto rest = shortest_path(path.back(), b, p, q, avoid);
        if (rest.empty()) return {};
        path.insert(path.end(), rest.begin() + 1, rest.end());
        return path;
    }

    // Area-weighted normal of the interface facets around v (each oriented
    // from its higher label to its lower one).
    Vec3 normal_at(VertexId v) const {
        std::vector<TetId> ball;
        mesh_.vertex_ball(v, ball);
        Vec3 n = Vec3::Zero();
        for (TetId t : ball)
            for (int i = 0; i < 4; ++i) {
                if (mesh_.vertex(t, i) == v || !is_interface(mesh_, t, i) || mesh_.label(t) < mesh_.label(mesh_.neighbor(t, i)))
                    continue;
                const auto& f = kTetFace[i];
                const Vec3 &x = mesh_.position(mesh_.vertex(t, f[0])), &y = mesh_.position(mesh_.vertex(t, f[1])),
                           &z = mesh_.position(mesh_.vertex(t, f[2]));
                n += (y - x).cross(z - x);
            }
        return n;
    }

    // The cut of the interface by the plane through segment (p, q) and the
    // surface normal, walked from a towards b: at each step the facets around
    // the current vertex give the next one, a vertex on the plane or a new
    // vertex where the plane crosses a facet edge (inserted there), always
    // forward along the segment and near it. Returns the vertices walked,
    // ending at b, or where the walk had to stop (no forward crossing, an
    // edge of another polyline, an insertion that would invert a tet).
    std::vector<VertexId> cut(VertexId a, VertexId b, const Vec3& p, const Vec3& q,
                              const std::unordered_set<VertexId>& used, EmbeddedPolylines& out) {
        std::vector<VertexId> path{a};
        const Vec3 d = q - p;
        const Vec3 na = normal_at(a), nb = normal_at(b);
        const Vec3 m = d.cross(na + (na.dot(nb) >= 0 ? nb : Vec3(-nb)));
        if (!(m.norm() > 0) || !(d.squaredNorm() > 0)) return path;
        const Vec3 unit = m.normalized();
        auto f = [&](const Vec3& x) { return unit.dot(x - p); };
        auto g = [&](const Vec3& x) { return (x - p).dot(d) / d.squaredNorm(); };
        std::unordered_set<VertexId> walked{a};
        std::vector<TetId> ball;
        VertexId cur = a;
        for (int step = 0; step < 4096; ++step) {
            if (interface_edge(cur, b) && free_edge(cur, b)) {
                path.push_back(b);
                return path;
            }
            const double g_cur = g(mesh_.position(cur));
            // the best forward candidate: a vertex on the plane, or an edge crossing
            VertexId vertex, u_best, w_best;
            Vec3 x_best;
            bool snap_move = false;  // vertex is an existing one to move to x_best
            double best = std::numeric_limits<double>::infinity(), bound = 0;
            // keeps the candidate nearest the segment: an existing vertex (moved to x if
            // `move`), or with no vertex a crossing at x on edge (u, w)
            auto offer = [&](double score, double length, VertexId y, const Vec3& x, bool move, VertexId u, VertexId w) {
                if (!(score < best)) return;
                best = score;
                bound = length;
                vertex = y;
                x_best = x;
                snap_move = move;
                u_best = u;
                w_best = w;
            };
            mesh_.vertex_ball(cur, ball);
            for (TetId t : ball)
                for (int i = 0; i < 4; ++i) {
                    if (mesh_.vertex(t, i) == cur || !is_interface(mesh_, t, i)) continue;
                    std::array<VertexId, 2> uw;
                    int n = 0;
                    for (int k : kTetFace[i])
                        if (mesh_.vertex(t, k) != cur) uw[n++] = mesh_.vertex(t, k);
                    const Vec3 &pu = mesh_.position(uw[0]), &pw = mesh_.position(uw[1]);
                    const double length = (pw - pu).norm();
                    for (VertexId y : uw) {
                        const Vec3& py = mesh_.position(y);
                        if (std::abs(f(py)) > tol_ || g(py) <= g_cur || g(py) >= 1 || used.count(y) || walked.count(y) ||
                            !free_edge(cur, y))
                            continue;
                        offer(distance_to_segment(py, p, q), length, y, py, false, {}, {});
                    }
                    const double fu = f(pu), fw = f(pw);
                    if (!((fu > tol_ && fw < -tol_) || (fu < -tol_ && fw > tol_))) continue;
                    const double s = fu / (fu - fw);
                    if (s < kSnapFraction || s > 1 - kSnapFraction) {  // next to an end: that vertex, moved onto the segment
                        const VertexId y = s < 0.5 ? uw[0] : uw[1];
                        const Vec3 py = mesh_.position(y), onto = closest_on_segment(py, p, q);
                        if (g(py) > g_cur && g(py) < 1 && !used.count(y) && !walked.count(y) && free_edge(cur, y) &&
                            movable(y) && move_if_positive(y, py, onto)) {
                            mesh_.set_position(y, py);  // a trial: moved if chosen
                            offer(distance_to_segment(py, p, q), length, y, onto, true, {}, {});
                            continue;
                        }
                    }
                    const Vec3 x = pu + s * (pw - pu);
                    if (g(x) <= g_cur || g(x) >= 1) continue;
                    offer(distance_to_segment(x, p, q), length, VertexId{}, x, false, uw[0], uw[1]);
                }
            if (!(best <= std::max(0.5 * bound, 0.1 * d.norm()))) return path;  // nothing forward near the segment
            if (snap_move) {
                mesh_.set_position(vertex, x_best);  // checked above
                ++out.snapped_crossings;
                vertices_.add(vertex);
                facets_.add_around(vertex);
            }
            if (!vertex.valid()) {  // a crossing: a new vertex on edge (u, w), unless it is another polyline's
                if (used_edges_.count(edge_key(u_best, w_best))) return path;
                const TetId t = mesh_.find_edge(u_best, w_best);
                if (!t.valid()) return path;
                const auto r = ops::insert_on_edge(mesh_, u_best, w_best, t, x_best, x_best, &tags_, &vertex);
                if (r != ops::InsertResult::AtPoint) return path;
                ++out.crossings;
                vertices_.add(vertex);
                facets_.add_around(vertex);
                update_graph(vertex, u_best, w_best);
            }
            path.push_back(vertex);
            walked.insert(vertex);
            cur = vertex;
        }
        return path;
    }

    // The interface graph after edge (u, w) was split by v.
    void update_graph(VertexId v, VertexId u, VertexId w) {
        adjacency_.resize(mesh_.vertex_capacity());
        auto erase = [&](VertexId x, VertexId y) {
            auto& l = adjacency_[x.index()];
            l.erase(std::remove(l.begin(), l.end(), y), l.end());
        };
        erase(u, w);
        erase(w, u);
        std::vector<TetId> ball;
        mesh_.vertex_ball(v, ball);
        auto& mine = adjacency_[v.index()];
        mine.clear();
        for (TetId t : ball)
            for (int i = 0; i < 4; ++i) {
                if (mesh_.vertex(t, i) == v || !is_interface(mesh_, t, i)) continue;
                for (int k : kTetFace[i])
                    if (mesh_.vertex(t, k) != v) mine.push_back(mesh_.vertex(t, k));
            }
        std::sort(mine.begin(), mine.end());
        mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
        for (VertexId y : mine) {
            auto& l = adjacency_[y.index()];
            l.insert(std::lower_bound(l.begin(), l.end(), v), v);
        }
    }

    // The shortest path of interface edges from a to b near segment (p, q)
    // avoiding `used` (but b); empty if none.
    std::vector<VertexId> shortest_path(VertexId a, VertexId b, const Vec3& p, const Vec3& q,
                                        const std::unordered_set<VertexId>& used) {
        constexpr double kDeviation = 2.0;
        std::unordered_map<VertexId, double> dist;
        std::unordered_map<VertexId, VertexId> from;
        using Item = std::pair<double, std::uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
        auto deviation = [&](VertexId v) { return distance_to_segment(mesh_.position(v), p, q); };
        dist[a] = 0;
        queue.push({0.0, a.value});
        while (!queue.empty()) {
            const auto [d, vi] = queue.top();
            queue.pop();
            const VertexId v(vi);
            if (d > dist[v]) continue;
            if (v == b) break;
            const double dv = deviation(v);
            for (VertexId w : adjacency_[v.index()]) {
                if ((w != b && used.count(w)) || !free_edge(v, w)) continue;
                const double nd = d + (mesh_.position(w) - mesh_.position(v)).norm() +
                                  kDeviation * 0.5 * (dv + deviation(w));
                const auto it = dist.find(w);
                if (it == dist.end() || nd < it->second) {
                    dist[w] = nd;
                    from[w] = v;
                    queue.push({nd, w.value});
                }
            }
        }
        if (!from.count(b)) return {};
        std::vector<VertexId> path{b};
        while (path.back() != a) path.push_back(from[path.back()]);
        std::reverse(path.begin(), path.end());
        return path;
    }

    TetMesh& mesh_;
    EdgeTags& tags_;
    std::string src_;
    double tol_;
    VertexLocator vertices_;
    FacetLocator facets_;
    std::vector<std::vector<VertexId>> adjacency_;
    std::unordered_set<std::uint64_t> used_edges_;
    std::vector<std::pair<VertexId, Vec3>> targets_;  // extra chain vertices, their place on the curve
    std::unordered_set<VertexId> pinned_;  // the vertices of user points
};

}  // namespace

EmbeddedPolylines embed_polylines(TetMesh& mesh, const FeatureSet& set, double turn_angle, EdgeTags& tags) {
    EmbeddedPolylines out;
    Embedder embedder(mesh, set, tags);
    embedder.embed(set, turn_angle, out);
    embedder.move_onto_curves(out);
    return out;
}

}  // namespace mavr::features
