// The layer of imaginary tets (Faraj et al. 2016, section 3.2.1, Fig. 3-4),
// built with TetGen (Hang Si, libtet 1.5).
//
// 1. The input's outer boundary: the faces with one incident tet (of every
//    component, cavities included).
// 2. Its convex hull (a Delaunay tetrahedralization of the boundary vertices
//    by TetGen: the faces with one tet), inflated: the hull vertices are
//    duplicated and pushed by offset x bounding-box diagonal along their
//    outward normals (area-weighted normals of the planar facets around them,
//    turned where needed so that they leave every incident facet's plane).
//    The inflated hull is the hull's triangulation on the pushed vertices:
//    each of its triangles lies beyond its original's plane, so it cannot
//    meet the input. Should it fold on itself (very sharp hulls), the convex
//    hull of the pushed vertices is used instead, which cannot.
// 3. A PLC of the inflated hull and every input boundary facet, with a hole
//    point inside each material component, tetrahedralized by TetGen with the
//    boundary preserved (-pq2YMS200: no Steiner point on any facet, no facet
//    merged; up to 200 Steiner points inside the layer for its tets' shape,
//    see tetrahedralize_layer). TetGen carves the material away; what remains is the layer and the cavities enclosed
//    by material, both imaginary space (label 0).
// 4. The layer tets are appended to the input (its points and tets keep their
//    indices), positively oriented, and the result is checked: every face has
//    at most two tets, the input boundary facets are all covered from the
//    outside, and the only faces left with one tet are the inflated hull's.
//
// TetGen runs in a child process (remesh/tetgen_process.hpp). Any failure (coincident
// or self-intersecting boundary, TetGen error or crash, failed check) leaves
// the mesh unchanged and is reported in the result's message. A boundary
// that self-intersects is refused before TetGen runs (CGAL's exact test,
// geometry/self_intersections.hpp); where the boundary is no polygon mesh
// (non-manifold edges or vertices) and TetGen fails, its -d check tells.
#include "remesh/imaginary_layer.hpp"

#include <mavr/predicates.hpp>
#include <mavr/tet_mesh.hpp>

#include "geometry/self_intersections.hpp"
#include "remesh/tetgen_process.hpp"

#include <Eigen/LU>
#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <variant>

namespace mavr {

namespace {

using Triangle = std::array<std::uint32_t, 3>;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// ---- face census ------------------------------------------------------------

/// One face of one tet, keyed by its sorted vertex indices.
struct FaceRecord {
    Triangle key;
    std::uint32_t tet;
    std::uint8_t face;  ///< local index of the opposite vertex
};

Triangle sorted(Triangle t) {
    std::sort(t.begin(), t.end());
    return t;
}

Triangle tet_face(const std::array<std::uint32_t, 4>& tet, int i) {
    return {tet[kTetFace[i][0]], tet[kTetFace[i][1]], tet[kTetFace[i][2]]};
}

/// Sorts face records by key (then tet): the copies of one face become a run.
void sort_census(std::vector<FaceRecord>& faces) {
    std::sort(faces.begin(), faces.end(), [](const FaceRecord& a, const FaceRecord& b) {
        return a.key != b.key ? a.key < b.key : a.tet < b.tet;
    });
}

/// All faces of `tets`, sorted so that the copies of one face are adjacent.
std::vector<FaceRecord> face_census(std::span<const std::array<std::uint32_t, 4>> tets) {
    std::vector<FaceRecord> faces;
    faces.reserve(4 * tets.size());
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (int i = 0; i < 4; ++i)
            faces.push_back({sorted(tet_face(tets[t], i)), static_cast<std::uint32_t>(t), static_cast<std::uint8_t>(i)});
    sort_census(faces);
    return faces;
}

/// Calls f(first, count) for each run of equal keys in a sorted census.
template <class F> void for_each_face_group(const std::vector<FaceRecord>& faces, F&& f) {
    for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i + 1;
        while (j < faces.size() && faces[j].key == faces[i].key) ++j;
        f(i, j - i);
        i = j;
    }
}

// ---- the input's outer boundary ----------------------------------------------

struct Boundary {
    std::vector<Triangle> facets;                     ///< oriented outwards
    std::vector<FaceRecord> facet_records;            ///< each facet's record in the census (same order)
    std::vector<std::array<std::uint32_t, 2>> glued;  ///< pairs of tets sharing a face
};

int tet_orientation(const MeshData& m, const std::array<std::uint32_t, 4>& t) {
    return orient3d(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]);
}

/// The boundary facets (one incident tet), outward for the tet's geometric
/// orientation; nullopt with `problem` set when a face has three tets or more.
std::optional<Boundary> outer_boundary(const MeshData& mesh, std::string& problem) {
    Boundary b;
    const auto faces = face_census(mesh.tets);
    for_each_face_group(faces, [&](std::size_t first, std::size_t count) {
        const FaceRecord& r = faces[first];
        if (count == 2) {
            b.glued.push_back({r.tet, faces[first + 1].tet});
        } else if (count == 1) {
            Triangle f = tet_face(mesh.tets[r.tet], r.face);
            if (tet_orientation(mesh, mesh.tets[r.tet]) < 0) std::swap(f[1], f[2]);
            b.facets.push_back(f);
            b.facet_records.push_back(r);
        } else if (problem.empty()) {
            problem = fmt::format("the face ({}, {}, {}) is shared by {} tets", r.key[0] + 1, r.key[1] + 1,
                                  r.key[2] + 1, count);
        }
    });
    if (!problem.empty()) return std::nullopt;
    return b;
}

// ---- material components (for TetGen's hole points) ---------------------------

class DisjointSets {
public:
    explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
    std::uint32_t find(std::uint32_t x) {
        while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b) { parent_[find(a)] = find(b); }
private:
    std::vector<std::uint32_t> parent_;
};

/// One point strictly inside each face-connected component of the input tets:
/// the centroid of the component's largest tet.
std::vector<Vec3> material_hole_points(const MeshData& mesh, const Boundary& boundary) {
    DisjointSets sets(mesh.tets.size());
    for (const auto& [a, b] : boundary.glued) sets.unite(a, b);
    std::vector<double> best_volume(mesh.tets.size(), 0.0);
    std::vector<std::uint32_t> best_tet(mesh.tets.size(), kNone);
    for (std::uint32_t t = 0; t < mesh.tets.size(); ++t) {
        const auto& v = mesh.tets[t];
        if (tet_orientation(mesh, v) == 0) continue;
        const double vol = std::abs(signed_volume(mesh.points[v[0]], mesh.points[v[1]], mesh.points[v[2]], mesh.points[v[3]]));
        const auto root = sets.find(t);
        if (best_tet[root] == kNone || vol > best_volume[root]) {
            best_volume[root] = vol;
            best_tet[root] = t;
        }
    }
    std::vector<Vec3> holes;
    for (auto t : best_tet) {
        if (t == kNone) continue;
        const auto& v = mesh.tets[t];
        holes.push_back((mesh.points[v[0]] + mesh.points[v[1]] + mesh.points[v[2]] + mesh.points[v[3]]) / 4.0);
    }
    return holes;
}

// ---- TetGen ------------------------------------------------------------------------

using TetgenMesh = tetgen_process::Result;
using TetgenFailure = tetgen_process::Failure;

double* copy_points(std::span<const Vec3> points) {
    auto* list = new double[3 * points.size()];
    for (std::size_t i = 0; i < points.size(); ++i)
        for (int k = 0; k < 3; ++k) list[3 * i + k] = points[i][k];
    return list;
}

/// Fills `in` with a PLC of triangular facets and hole points (tetgenio frees it).
void set_plc(tetgenio& in, std::span<const Vec3> points, std::span<const Triangle> facets,
             std::span<const Vec3> holes) {
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(points.size());
    in.pointlist = copy_points(points);
    in.numberoffacets = static_cast<int>(facets.size());
    in.facetlist = new tetgenio::facet[facets.size()];
    for (std::size_t i = 0; i < facets.size(); ++i)
        tetgen_process::set_triangle(in.facetlist[i], static_cast<int>(facets[i][0]), static_cast<int>(facets[i][1]),
                                     static_cast<int>(facets[i][2]));
    in.numberofholes = static_cast<int>(holes.size());
    in.holelist = holes.empty() ? nullptr : copy_points(holes);
}

/// TetGen's -d check of the input boundary alone: a description of its
/// self-intersections, or empty when it finds none (or cannot tell).
std::string boundary_self_intersections(std::span<const Vec3> points, std::span<const Triangle> facets) {
    tetgenio in;
    set_plc(in, points, facets, {});
    // p: PLC, d: detect intersecting facets (and stop), M: facets as given, Q: quiet
    auto run = tetgen_process::run("pdMQ", in);
    if (const auto* out = std::get_if<TetgenMesh>(&run); out && out->num_trifaces > 0)
        return fmt::format("TetGen -d finds {} boundary triangles crossing others", out->num_trifaces);
    return {};
}

// ---- convex hull and its inflation ------------------------------------------------

/// The convex hull of `points` (not all coplanar), as outward triangles
/// indexing `points`: the faces with one tet of TetGen's Delaunay
/// tetrahedralization (exact predicates: coplanar hull points are kept).
/// (An in-process CGAL Delaunay triangulation gives the same hull 10-40 ms
/// sooner, but its facets come in another order, and TetGen's layer from
/// them differs: octopus-low at 2x, 2.5-3.1e-2 -> 4.0e-2 at three targets
/// near 0.11, the bound 4.0e-2; measured in session 17, not kept.)
std::optional<std::vector<Triangle>> convex_hull(std::span<const Vec3> points, std::string& problem) {
    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(points.size());
    in.pointlist = copy_points(points);
    // Q quiet, n neighbours (-1 across the hull), J every point kept at its index.
    auto run = tetgen_process::run("QnJ", in);
    if (auto* failure = std::get_if<TetgenFailure>(&run)) {
        problem = fmt::format("the convex hull of the input failed (TetGen: {})", failure->what);
        return std::nullopt;
    }
    const auto& out = std::get<TetgenMesh>(run);
    std::vector<Triangle> hull;
    for (std::size_t t = 0; t < out.tets.size() && t < out.neighbors.size(); ++t) {
        const auto& tet = out.tets[t];
        for (int i = 0; i < 4; ++i) {
            if (out.neighbors[t][i] >= 0) continue;
            Triangle f = tet_face(tet, i);
            if (orient3d(points[tet[0]], points[tet[1]], points[tet[2]], points[tet[3]]) < 0) std::swap(f[1], f[2]);
            hull.push_back(f);
        }
    }
    if (hull.size() < 4) {
        problem = "the input's vertices are coplanar: it has no volume";
        return std::nullopt;
    }
    return hull;
}

/// The smallest cosine between `n` and the normals.
double margin(const Vec3& n, std::span<const Vec3> normals) {
    double m = 2.0;
    for (const auto& f : normals) m = std::min(m, n.dot(f));
    return m;
}

/// The unit vector closest in angle to all the unit normals (the centre of
/// their smallest enclosing spherical cap), among the candidates that define
/// it: one normal, the bisector of two, the vector equidistant from three.
/// Exact enough for the few distinct facet normals around a hull vertex;
/// beyond kMaxNormals, a perceptron walk from `start`.
Vec3 max_margin_direction(std::span<const Vec3> normals, const Vec3& start) {
    constexpr std::size_t kMaxNormals = 24;
    Vec3 best = start;
    double best_margin = margin(start, normals);
    const auto consider = [&](const Vec3& n) {
        if (!n.allFinite() || n.squaredNorm() == 0.0) return;
        const Vec3 u = n.normalized();
        if (const double m = margin(u, normals); m > best_margin) {
            best_margin = m;
            best = u;
        }
    };
    const std::size_t k = normals.size();
    if (k > kMaxNormals) {
        Vec3 w = start;
        for (int step = 0; step < 1000 && best_margin <= 0.0; ++step) {
            const auto worst = std::min_element(normals.begin(), normals.end(),
                                                [&](const Vec3& a, const Vec3& b) { return w.dot(a) < w.dot(b); });
            w = (w.normalized() + *worst).eval();
            consider(w);
        }
        return best;
    }
    for (std::size_t i = 0; i < k; ++i) {
        consider(normals[i]);
        for (std::size_t j = i + 1; j < k; ++j) {
            consider(normals[i] + normals[j]);
            for (std::size_t l = j + 1; l < k; ++l) {
                Eigen::Matrix3d m;
                m.row(0) = normals[i];
                m.row(1) = normals[j];
                m.row(2) = normals[l];
                const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
                if (lu.isInvertible()) consider(lu.solve(Vec3::Ones()));
            }
        }
    }
    return best;
}

/// An outward direction at a hull vertex: the area-weighted normal of the
/// facets around it, unless it comes within ~78 degrees of leaving one of
/// their planes; then the direction farthest from all of them. Along it the
/// vertex leaves every incident facet's plane, so the pushed hull triangles
/// stay clear of the hull and the hull of the pushed vertices contains the
/// hull strictly.
Vec3 outward_direction(const Vec3& area_weighted, std::span<const Vec3> normals) {
    constexpr double kMinCos = 0.2;
    const Vec3 n = area_weighted.normalized();
    if (margin(n, normals) >= kMinCos) return n;
    return max_margin_direction(normals, n);
}

/// The hull's planar facets: edge-adjacent hull triangles lying exactly in one
/// plane form one facet. Returns, per triangle, its facet's area vector (twice
/// the area times the outward unit normal), the same for all its triangles.
std::vector<Vec3> planar_facet_area_vectors(std::span<const Triangle> hull, std::span<const Vec3> points) {
    struct EdgeUse {
        std::array<std::uint32_t, 2> edge;
        std::uint32_t triangle;
        std::uint32_t opposite;  ///< the triangle's third vertex
    };
    std::vector<EdgeUse> uses;
    for (std::uint32_t t = 0; t < hull.size(); ++t)
        for (int i = 0; i < 3; ++i) {
            const auto a = hull[t][i], b = hull[t][(i + 1) % 3];
            uses.push_back({{std::min(a, b), std::max(a, b)}, t, hull[t][(i + 2) % 3]});
        }
    std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) { return x.edge < y.edge; });
    DisjointSets facets(hull.size());
    for (std::size_t i = 0; i + 1 < uses.size(); ++i) {
        if (uses[i].edge != uses[i + 1].edge) continue;
        const auto& f = hull[uses[i].triangle];
        if (orient3d(points[f[0]], points[f[1]], points[f[2]], points[uses[i + 1].opposite]) == 0)
            facets.unite(uses[i].triangle, uses[i + 1].triangle);
    }
    std::vector<Vec3> facet_sum(hull.size(), Vec3::Zero());
    for (std::uint32_t t = 0; t < hull.size(); ++t) {
        const auto& f = hull[t];
        facet_sum[facets.find(t)] += (points[f[1]] - points[f[0]]).cross(points[f[2]] - points[f[0]]);
    }
    std::vector<Vec3> per_triangle(hull.size());
    for (std::uint32_t t = 0; t < hull.size(); ++t) per_triangle[t] = facet_sum[facets.find(t)];
    return per_triangle;
}

/// The hull's vertices pushed outwards by `distance` along their outward
/// directions, from the area-weighted normals of the planar facets around
/// them: all the vertices of one hull edge or planar facet move alike, so
/// that flat parts of the hull stay flat. Indexed like `points` (the points
/// off the hull are left where they are, unused).
std::vector<Vec3> pushed_hull_vertices(std::span<const Triangle> hull, std::span<const Vec3> points, double distance) {
    const auto area_vectors = planar_facet_area_vectors(hull, points);
    std::vector<std::vector<Vec3>> around(points.size());  // distinct facet area vectors at each vertex
    for (std::size_t t = 0; t < hull.size(); ++t)
        for (auto v : hull[t])
            if (std::find(around[v].begin(), around[v].end(), area_vectors[t]) == around[v].end())
                around[v].push_back(area_vectors[t]);
    std::vector<Vec3> pushed(points.begin(), points.end()), normals;
    for (std::size_t v = 0; v < points.size(); ++v) {
        if (around[v].empty()) continue;
        Vec3 weighted = Vec3::Zero();
        normals.clear();
        for (const auto& a : around[v]) {
            weighted += a;
            normals.push_back(a.normalized());
        }
        pushed[v] += distance * outward_direction(weighted, normals);
    }
    return pushed;
}

double bounding_box_diagonal(std::span<const Vec3> points) {
    Eigen::AlignedBox3d box;
    for (const auto& p : points) box.extend(p);
    return box.diagonal().norm();
}

/// Keeps the points the triangles use, renumbering the triangles.
std::vector<Vec3> compact_points(std::span<const Vec3> points, std::vector<Triangle>& triangles) {
    std::vector<std::uint32_t> index(points.size(), kNone);
    std::vector<Vec3> kept;
    for (auto& f : triangles)
        for (auto& v : f) {
            if (index[v] == kNone) {
                index[v] = static_cast<std::uint32_t>(kept.size());
                kept.push_back(points[v]);
            }
            v = index[v];
        }
    return kept;
}

/// The outer boundary of the PLC: the inflated hull, its own points.
struct Shell {
    std::vector<Vec3> points;
    std::vector<Triangle> facets;  ///< outward
};

/// The hull's triangles on the pushed vertices: every triangle lies beyond
/// its original's plane, so the surface cannot meet the input (it may fold on
/// itself where the hull is very sharp; inflated_convex_shell() cannot).
Shell inflated_hull_surface(std::span<const Triangle> hull, std::span<const Vec3> points, double distance) {
    Shell shell;
    shell.facets.assign(hull.begin(), hull.end());
    shell.points = compact_points(pushed_hull_vertices(hull, points, distance), shell.facets);
    return shell;
}

/// The convex hull of the pushed vertices: embedded whatever the hull's
/// shape, but nearly flat parts of it get sliver tets.
std::optional<Shell> inflated_convex_shell(const Shell& surface, std::string& problem) {
    auto facets = convex_hull(surface.points, problem);
    if (!facets) return std::nullopt;
    Shell shell;
    shell.facets = std::move(*facets);
    shell.points = compact_points(surface.points, shell.facets);
    return shell;
}

// ---- the layer --------------------------------------------------------------------

struct Layer {
    std::vector<Vec3> new_points;                    ///< appended after the input's
    std::vector<std::array<std::uint32_t, 4>> tets;  ///< in merged indices, positive
    std::vector<Triangle> hull;                      ///< the inflated hull, merged indices
};

/// Turns TetGen's output into layer tets in the merged numbering: TetGen point
/// i < boundary_vertices.size() is input vertex boundary_vertices[i]; the
/// others (inflated hull, Steiner points) are appended when used.
std::optional<Layer> extract_layer(const TetgenMesh& out, const MeshData& mesh,
                                   std::span<const std::uint32_t> boundary_vertices,
                                   std::span<const Triangle> hull_facets, std::span<const Vec3> plc_points,
                                   std::string& problem) {
    const std::size_t nb = boundary_vertices.size();
    if (out.points.size() < plc_points.size() ||
        !std::equal(plc_points.begin(), plc_points.end(), out.points.begin())) {
        problem = "TetGen renumbered, moved or dropped input points (coincident vertices?)";
        return std::nullopt;
    }
    Layer layer;
    std::vector<std::uint32_t> merged(out.points.size(), kNone);
    for (std::size_t i = 0; i < nb; ++i) merged[i] = boundary_vertices[i];
    auto merged_index = [&](std::uint32_t i) {
        if (merged[i] == kNone) {
            merged[i] = static_cast<std::uint32_t>(mesh.points.size() + layer.new_points.size());
            layer.new_points.push_back(out.points[i]);
        }
        return merged[i];
    };
    for (const auto& f : hull_facets)
        layer.hull.push_back({merged_index(static_cast<std::uint32_t>(f[0] + nb)),
                              merged_index(static_cast<std::uint32_t>(f[1] + nb)),
                              merged_index(static_cast<std::uint32_t>(f[2] + nb))});
    auto position = [&](std::uint32_t v) -> const Vec3& {
        return v < mesh.points.size() ? mesh.points[v] : layer.new_points[v - mesh.points.size()];
    };
    for (std::size_t t = 0; t < out.tets.size(); ++t) {
        auto tet = out.tets[t];
        for (auto& v : tet) v = merged_index(v);
        const int s = orient3d(position(tet[0]), position(tet[1]), position(tet[2]), position(tet[3]));
        if (s == 0) {
            problem = fmt::format("TetGen made a flat tet ({} of {})", t + 1, out.tets.size());
            return std::nullopt;
        }
        if (s < 0) std::swap(tet[2], tet[3]);
        layer.tets.push_back(tet);
    }
    return layer;
}

/// The merged complex conforms and is closed by the inflated hull: no face has
/// three tets, faces with one tet are exactly the hull's, and the tet across
/// each input boundary facet lies on its outer side. Empty when all holds.
/// The faces of the layer's tets and the input's boundary facets are all it
/// takes (the input's other faces have their two input tets, outer_boundary
/// checked; a layer face on one of them is left alone here, so it is
/// reported as not on the hull): a fifth of the census of all the tets.
std::string check_layer(const MeshData& mesh, const Boundary& boundary, const Layer& layer) {
    const auto input_tets = static_cast<std::uint32_t>(mesh.tets.size());
    std::vector<FaceRecord> faces = boundary.facet_records;
    faces.reserve(faces.size() + 4 * layer.tets.size());
    for (std::size_t t = 0; t < layer.tets.size(); ++t)
        for (int i = 0; i < 4; ++i)
            faces.push_back({sorted(tet_face(layer.tets[t], i)), input_tets + static_cast<std::uint32_t>(t),
                             static_cast<std::uint8_t>(i)});
    sort_census(faces);
    auto tet = [&](std::uint32_t t) -> const std::array<std::uint32_t, 4>& {
        return t < input_tets ? mesh.tets[t] : layer.tets[t - input_tets];
    };
    std::vector<Triangle> hull_keys;
    for (const auto& f : layer.hull) hull_keys.push_back(sorted(f));
    std::sort(hull_keys.begin(), hull_keys.end());
    auto position = [&](std::uint32_t v) -> const Vec3& {
        return v < mesh.points.size() ? mesh.points[v] : layer.new_points[v - mesh.points.size()];
    };

    std::string problem;
    std::size_t open_faces = 0;
    for_each_face_group(faces, [&](std::size_t first, std::size_t count) {
        if (!problem.empty()) return;
        const FaceRecord& a = faces[first];
        if (count > 2) {
            problem = fmt::format("a face is shared by {} tets after the layer was added", count);
        } else if (count == 1) {
            ++open_faces;
            if (a.tet < input_tets)
                problem = "an input boundary facet is not covered by the layer";
            else if (!std::binary_search(hull_keys.begin(), hull_keys.end(), a.key))
                problem = "the layer has a boundary face that is not on the inflated hull";
        } else if (const FaceRecord& b = faces[first + 1]; a.tet < input_tets && b.tet >= input_tets) {
            // an input boundary facet: the two tets' far vertices on opposite sides
            const Triangle f = tet_face(tet(a.tet), a.face);
            const int inner = orient3d(position(f[0]), position(f[1]), position(f[2]), position(tet(a.tet)[a.face]));
            const int outer = orient3d(position(f[0]), position(f[1]), position(f[2]), position(tet(b.tet)[b.face]));
            if (inner != 0 && inner == outer) problem = "a layer tet overlaps an input tet";
        }
    });
    if (problem.empty() && open_faces != hull_keys.size()) problem = "the inflated hull is not entirely covered";
    return problem;
}

/// The input's outer boundary as TetGen sees it: its vertices (the first
/// points of every PLC) and its facets in their numbering.
struct BoundaryPlc {
    std::vector<std::uint32_t> vertices;  ///< input index of each PLC point
    std::vector<Vec3> points;
    std::vector<Triangle> facets;
    std::vector<Vec3> holes;              ///< one inside each material component
};

BoundaryPlc boundary_plc(const MeshData& mesh, const Boundary& boundary) {
    BoundaryPlc plc;
    std::vector<std::uint32_t> local(mesh.points.size(), kNone);
    for (const auto& f : boundary.facets) {
        Triangle g{};
        for (int k = 0; k < 3; ++k) {
            if (local[f[k]] == kNone) {
                local[f[k]] = static_cast<std::uint32_t>(plc.vertices.size());
                plc.vertices.push_back(f[k]);
                plc.points.push_back(mesh.points[f[k]]);
            }
            g[k] = local[f[k]];
        }
        plc.facets.push_back(g);
    }
    plc.holes = material_hole_points(mesh, boundary);
    return plc;
}

/// Two distinct boundary vertices at the same position (TetGen would merge
/// them, and no layer fits between them), as a message; empty if none.
std::string coincident_vertices(const BoundaryPlc& plc) {
    std::vector<std::uint32_t> order(plc.points.size());
    std::iota(order.begin(), order.end(), 0u);
    const auto less = [&](std::uint32_t a, std::uint32_t b) {
        const Vec3 &p = plc.points[a], &q = plc.points[b];
        return std::tie(p.x(), p.y(), p.z()) < std::tie(q.x(), q.y(), q.z());
    };
    std::sort(order.begin(), order.end(), less);
    for (std::size_t i = 0; i + 1 < order.size(); ++i)
        if (plc.points[order[i]] == plc.points[order[i + 1]]) {
            const auto a = std::min(plc.vertices[order[i]], plc.vertices[order[i + 1]]);
            const auto b = std::max(plc.vertices[order[i]], plc.vertices[order[i + 1]]);
            const Vec3& p = plc.points[order[i]];
            return fmt::format("boundary vertices {} and {} are coincident, at ({}, {}, {}): parts that touch must "
                               "share their vertices",
                               a + 1, b + 1, p.x(), p.y(), p.z());
        }
    return {};
}

struct Attempt {
    std::optional<Layer> layer;
    int tetgen_code = 0;  ///< TetGen's error code when it failed
    std::string problem;
};

/// Tetrahedralizes the space between the input's boundary and the shell,
/// carving the material away, and checks the result.
Attempt tetrahedralize_layer(const MeshData& mesh, const Boundary& boundary, const BoundaryPlc& input, const Shell& shell) {
    const auto nb = static_cast<std::uint32_t>(input.points.size());
    std::vector<Vec3> points = input.points;
    points.insert(points.end(), shell.points.begin(), shell.points.end());
    std::vector<Triangle> facets = input.facets;
    for (const auto& f : shell.facets) facets.push_back({f[0] + nb, f[1] + nb, f[2] + nb});

    tetgenio in;
    set_plc(in, points, facets, input.holes);
    // p: PLC, q2: Steiner points inside the layer until every tet's
    // radius-edge ratio is at most 2 (without, the layer's tets join the
    // boundary vertices to the hull's directly, many of them nearly flat, and
    // a surface vertex moved by a fraction of an edge inverts one: collapses,
    // smoothing and the curve embedding are refused next to the boundary;
    // free curve on cgal_sphere 0.5x: min dihedral 20.9 -> 30.0, frozen at 2x
    // 18.4 -> 29.0, fandisk 1x with creases 26.7 -> 27.5), S200: at most 200
    // of them (with Y, TetGen tries about 20 circumcentres for each point it
    // keeps, most rejected for encroaching a preserved facet: 1 ms per point
    // on hand.mesh, 4 ms on fandisk, whose layer took 7 s for 1738 points;
    // with the first 200, hand's layer takes 0.5 s instead of 1.3 and its
    // minimum stays 30.0 at 1x, fandisk with creases 27.5 / 30.0 at 1x / 2x
    // instead of 30.0 / 26.1, and no other benchmark input reaches 200),
    // Y: no Steiner point on any facet, M: facets kept as given (no merging
    // of coplanar ones), J: every input point kept at its index, Q: quiet.
    auto run = tetgen_process::run("pq2YMJQS200", in);
    Attempt attempt;
    if (auto* failure = std::get_if<TetgenFailure>(&run)) {
        attempt.tetgen_code = failure->code;
        attempt.problem = "TetGen: " + failure->what;
        return attempt;
    }
    attempt.layer = extract_layer(std::get<TetgenMesh>(run), mesh, input.vertices, shell.facets, points, attempt.problem);
    if (attempt.layer) {
        attempt.problem = check_layer(mesh, boundary, *attempt.layer);
        if (!attempt.problem.empty()) attempt.layer.reset();
    }
    return attempt;
}

ImaginaryLayerResult not_built(const std::string& why) {
    ImaginaryLayerResult r;
    r.message = why;
    return r;
}

}  // namespace

ImaginaryLayerResult add_imaginary_layer(MeshData& mesh, const ImaginaryLayerOptions& options) {
    if (std::any_of(mesh.tet_labels.begin(), mesh.tet_labels.end(), [](Label l) { return l == kBackground; })) {
        ImaginaryLayerResult r;
        r.already_present = true;
        r.message = "the input has label-0 (imaginary) tets already: kept as they are";
        return r;
    }
    try {
        check_consistency(mesh, "the input mesh");
    } catch (const Error& e) {
        return not_built(e.what());
    }
    if (mesh.tets.empty()) return not_built("the input has no tets");
    if (!(options.offset > 0.0)) return not_built(fmt::format("the hull offset must be positive (got {})", options.offset));

    std::string problem;
    const auto boundary = outer_boundary(mesh, problem);
    if (!boundary) return not_built("the input is not a conforming tet mesh: " + problem);
    const auto input = boundary_plc(mesh, *boundary);
    if (auto coincident = coincident_vertices(input); !coincident.empty()) return not_built(coincident);
    // A self-intersecting boundary cannot be a PLC's: TetGen would fail on it,
    // after most of its work (the ring: two TetGen runs, 0.13 s of a 0.30 s
    // remesh at 2x). Told first where the boundary is a polygon mesh.
    const std::optional<std::size_t> crossing = self_intersecting_pairs(input.points, input.facets);
    if (crossing && *crossing > 0)
        return not_built(fmt::format("the input boundary self-intersects ({} pairs of its {} triangles cross)",
                                     *crossing, input.facets.size()));
    const auto hull = convex_hull(input.points, problem);
    if (!hull) return not_built(problem);
    const double distance = options.offset * bounding_box_diagonal(input.points);

    const Shell surface = inflated_hull_surface(*hull, input.points, distance);
    std::string shell_note;
    auto attempt = tetrahedralize_layer(mesh, *boundary, input, surface);
    if (!attempt.layer) {
        // Whose fault? The input's if its boundary self-intersects; else the
        // inflated surface may fold: its convex hull cannot.
        // (Where the boundary is a polygon mesh, self_intersecting_pairs has told already.)
        if (!crossing)
            if (const auto found = boundary_self_intersections(input.points, input.facets); !found.empty())
                return not_built(fmt::format("the input boundary self-intersects ({}; {})", found, attempt.problem));
        const auto convex = inflated_convex_shell(surface, problem);
        if (!convex) return not_built(problem);
        auto second = tetrahedralize_layer(mesh, *boundary, input, *convex);
        if (!second.layer)
            return not_built(fmt::format("no layer could be fitted around the input (inflated hull surface: {}; "
                                         "its convex hull: {})",
                                         attempt.problem, second.problem));
        attempt = std::move(second);
        shell_note = " (outer boundary: the convex hull of the pushed hull vertices; their surface folded)";
    }

    const Layer& layer = *attempt.layer;
    ImaginaryLayerResult result;
    result.built = true;
    result.tets_added = layer.tets.size();
    result.points_added = layer.new_points.size();
    mesh.points.insert(mesh.points.end(), layer.new_points.begin(), layer.new_points.end());
    mesh.tets.insert(mesh.tets.end(), layer.tets.begin(), layer.tets.end());
    mesh.tet_labels.resize(mesh.tets.size(), kBackground);
    result.message = fmt::format("imaginary layer: {} tets and {} points added{}", result.tets_added,
                                 result.points_added, shell_note);
    return result;
}

}  // namespace mavr
