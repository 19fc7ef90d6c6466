// TetMesh construction from a tet soup, export, editing and compaction.
//
// Adjacency is built through vertex stars (compressed incidence lists), which
// needs 4 extra integers per tet for the duration of the build instead of a
// hash table of all faces. Boundary facets are capped with dummy tets
// (Faraj et al. 2016, section 3.2.1); dummy tets are glued to each other
// around every boundary edge, geometrically paired where the outer boundary
// is non-manifold (several parts meeting along an edge).
#include <mavr/predicates.hpp>
#include <mavr/tet_mesh.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>
#include <tuple>
#include <type_traits>

namespace mavr {

namespace {

constexpr std::uint32_t kUnglued = std::numeric_limits<std::uint32_t>::max();

std::uint32_t pack(TetId t, int face) { return (t.value << 2) | static_cast<std::uint32_t>(face); }

struct DummyFace {
    VertexId lo, hi;  // the boundary edge of the dummy face (lo < hi)
    TetId dummy;
    int face;         // local face of the dummy tet (0..2)
};

// Pairs the 2k dummy faces around one non-manifold boundary edge (p,q) by the
// cyclic order of their boundary facets: each outside gap between two
// consecutive facets becomes one glued pair of dummy faces.
void pair_around_edge(TetMesh& mesh, VertexId p, VertexId q, std::span<const DummyFace> group,
                      const std::vector<TetId>& facet_tet) {
    const Vec3 origin = mesh.position(p);
    const Vec3 axis = (mesh.position(q) - origin).normalized();
    Vec3 e1 = axis.unitOrthogonal();
    const Vec3 e2 = axis.cross(e1);
    auto angle = [&](VertexId v) {
        const Vec3 d = mesh.position(v) - origin;
        return std::atan2(d.dot(e2), d.dot(e1));
    };
    struct Item { double theta; bool outside_ccw; const DummyFace* face; };
    std::vector<Item> items;
    for (const auto& f : group) {
        // The dummy tet is (a, b, c, D): its boundary facet's third vertex is
        // the one that is neither p, q nor the dummy vertex.
        VertexId r;
        for (VertexId v : mesh.vertices(f.dummy))
            if (v != p && v != q && !mesh.is_dummy(v)) r = v;
        const TetId real = facet_tet[f.dummy.index()];
        VertexId s;  // the material tet's vertex opposite the boundary facet
        for (VertexId v : mesh.vertices(real))
            if (v != p && v != q && v != r) s = v;
        const double theta = angle(r);
        double delta = angle(s) - theta;
        while (delta < 0) delta += 2 * std::numbers::pi;
        while (delta >= 2 * std::numbers::pi) delta -= 2 * std::numbers::pi;
        items.push_back({theta, delta > std::numbers::pi, &f});
    }
    std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.theta < y.theta; });
    const std::size_t n = items.size();
    // Start at a facet whose outside side is counter-clockwise; its partner is
    // the next facet counter-clockwise, whose outside is clockwise.
    std::size_t start = n;
    for (std::size_t i = 0; i < n; ++i)
        if (items[i].outside_ccw) { start = i; break; }
    if (start == n)
        throw Error(fmt::format("non-manifold boundary edge ({}, {}): cannot order its facets",
                                p.value + 1, q.value + 1));
    for (std::size_t k = 0; k < n; k += 2) {
        const Item& x = items[(start + k) % n];
        const Item& y = items[(start + k + 1) % n];
        if (!x.outside_ccw || y.outside_ccw)
            throw Error(fmt::format("non-manifold boundary edge ({}, {}): facets do not alternate "
                                    "between material and outside",
                                    p.value + 1, q.value + 1));
        mesh.glue(x.face->dummy, x.face->face, y.face->dummy, y.face->face);
    }
}

}  // namespace

TetMesh TetMesh::from_mesh_data(const MeshData& data, const TetMeshBuildOptions& options) {
    check_consistency(data, "mesh");
    if (data.tets.empty()) throw Error("mesh: no tetrahedra");
    if (data.tets.size() >= (std::size_t{1} << 30) / 2)
        throw Error(fmt::format("mesh: {} tets is more than mavr supports (2^29)", data.tets.size()));
    TetMesh mesh;
    const std::size_t nv = data.points.size();
    const std::size_t nt = data.tets.size();
    mesh.positions_ = data.points;
    mesh.positions_.push_back(Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    mesh.dummy_ = VertexId(nv);
    mesh.incident_.assign(nv + 1, TetId{});
    mesh.tets_.resize(nt);

    for (std::size_t t = 0; t < nt; ++t) {
        TetRecord& r = mesh.tets_[t];
        r.label = data.tet_labels[t];
        r.adjacency = {kUnglued, kUnglued, kUnglued, kUnglued};
        auto& tv = r.vertices;
        for (int i = 0; i < 4; ++i) tv[i] = VertexId(data.tets[t][i]);
        if (r.label < 0)
            throw Error(fmt::format("mesh: tetrahedron {} has negative label {} (reserved for dummy tets)",
                                    t + 1, r.label));
        if (options.reorient_inverted) {
            const auto& P = mesh.positions_;
            if (orient3d(P[tv[0].index()], P[tv[1].index()], P[tv[2].index()], P[tv[3].index()]) < 0)
                std::swap(tv[2], tv[3]);
        }
        for (VertexId v : tv) mesh.incident_[v.index()] = TetId(t);
    }

    // Vertex stars in compressed form.
    std::vector<std::uint32_t> offset(nv + 1, 0);
    for (const TetRecord& r : mesh.tets_)
        for (VertexId v : r.vertices) ++offset[v.index() + 1];
    std::partial_sum(offset.begin(), offset.end(), offset.begin());
    std::vector<std::uint32_t> star(offset.back());
    {
        std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
        for (std::size_t t = 0; t < nt; ++t)
            for (VertexId v : mesh.tets_[t].vertices) star[fill[v.index()]++] = static_cast<std::uint32_t>(t);
    }

    // Glue faces: the other tet sharing a face is in the star of its first vertex.
    std::vector<std::pair<TetId, int>> boundary;
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tv = mesh.tets_[t].vertices;
        for (int i = 0; i < 4; ++i) {
            if (mesh.tets_[t].adjacency[i] != kUnglued) continue;
            const VertexId a = tv[kTetFace[i][0]], b = tv[kTetFace[i][1]], c = tv[kTetFace[i][2]];
            TetId match;
            int match_face = -1;
            for (std::uint32_t k = offset[a.index()]; k < offset[a.index() + 1]; ++k) {
                const TetId u(star[k]);
                if (u.index() == t) continue;
                const int jb = mesh.local_index(u, b), jc = mesh.local_index(u, c);
                if (jb < 0 || jc < 0) continue;
                const int ja = mesh.local_index(u, a);
                if (match.valid())
                    throw Error(fmt::format("mesh: face ({}, {}, {}) is shared by more than two tetrahedra "
                                            "({}, {}, {}): not a conforming tet mesh",
                                            a.value + 1, b.value + 1, c.value + 1, t + 1, match.value + 1,
                                            u.value + 1));
                match = u;
                match_face = 6 - ja - jb - jc;
            }
            if (!match.valid()) {
                boundary.emplace_back(TetId(t), i);
                continue;
            }
            if (mesh.tets_[match.index()].adjacency[match_face] != kUnglued)
                throw Error(fmt::format("mesh: face ({}, {}, {}) is shared by more than two tetrahedra",
                                        a.value + 1, b.value + 1, c.value + 1));
            mesh.glue(TetId(t), i, match, match_face);
        }
    }
    std::vector<std::uint32_t>().swap(star);
    std::vector<std::uint32_t>().swap(offset);

    // Cap boundary facets with dummy tets (a, b, c, D): (a, b, c) is the
    // facet as the material tet sees it from inside, so the dummy tet is
    // combinatorially positive and its face 3 is the facet.
    std::vector<TetId> facet_tet;  // dummy tet -> the material tet it caps
    std::vector<DummyFace> dummy_faces;
    mesh.tets_.reserve(nt + boundary.size());
    for (auto [t, i] : boundary) {
        const auto tv = mesh.tets_[t.index()].vertices;  // (a copy: add_tet may reallocate)
        const std::array<VertexId, 4> dv{tv[kTetFace[i][0]], tv[kTetFace[i][1]], tv[kTetFace[i][2]], mesh.dummy_};
        const TetId d = mesh.add_tet(dv, kDummyLabel);
        mesh.glue(d, 3, t, i);
        if (facet_tet.size() <= d.index()) facet_tet.resize(d.index() + 1);
        facet_tet[d.index()] = t;
        for (int f = 0; f < 3; ++f) {
            // face f (opposite dv[f]) holds the boundary edge of the two others
            VertexId x = dv[(f + 1) % 3], y = dv[(f + 2) % 3];
            if (y < x) std::swap(x, y);
            dummy_faces.push_back({x, y, d, f});
        }
    }
    std::sort(dummy_faces.begin(), dummy_faces.end(), [](const DummyFace& x, const DummyFace& y) {
        return std::tie(x.lo, x.hi, x.dummy) < std::tie(y.lo, y.hi, y.dummy);
    });
    for (std::size_t k = 0; k < dummy_faces.size();) {
        std::size_t end = k;
        while (end < dummy_faces.size() && dummy_faces[end].lo == dummy_faces[k].lo &&
               dummy_faces[end].hi == dummy_faces[k].hi)
            ++end;
        const std::size_t count = end - k;
        if (count % 2 != 0)
            throw Error(fmt::format("mesh: boundary edge ({}, {}) has {} boundary facets: not a closed "
                                    "boundary",
                                    dummy_faces[k].lo.value + 1, dummy_faces[k].hi.value + 1, count));
        if (count == 2)
            mesh.glue(dummy_faces[k].dummy, dummy_faces[k].face, dummy_faces[k + 1].dummy,
                      dummy_faces[k + 1].face);
        else
            pair_around_edge(mesh, dummy_faces[k].lo, dummy_faces[k].hi,
                             std::span<const DummyFace>(dummy_faces.data() + k, count), facet_tet);
        k = end;
    }

    // Unused input vertices are not part of the mesh.
    for (std::size_t v = 0; v < nv; ++v)
        if (!mesh.incident_[v].valid()) mesh.free_vertices_.push_back(VertexId(v));
    return mesh;
}

MeshData TetMesh::to_mesh_data(const ExportOptions& options) const {
    MeshData out;
    std::vector<std::uint32_t> renumber(vertex_capacity(), kUnglued);
    auto exported = [&](TetId t) { return label(t) > 0 || (options.keep_background && is_imaginary_label(label(t))); };
    for_each_tet([&](TetId t) {
        if (!exported(t)) return;
        for (VertexId v : vertices(t)) renumber[v.index()] = 0;
    });
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < vertex_capacity(); ++v)
        if (renumber[v] == 0) {
            renumber[v] = next++;
            out.points.push_back(positions_[v]);
        }
    for_each_tet([&](TetId t) {
        if (!exported(t)) return;
        const auto& tv = vertices(t);
        out.tets.push_back({renumber[tv[0].index()], renumber[tv[1].index()], renumber[tv[2].index()],
                            renumber[tv[3].index()]});
        out.tet_labels.push_back(is_imaginary_label(label(t)) ? kBackground : label(t));  // no imaginary sub-label leaves
    });
    if (options.vertex_map) *options.vertex_map = renumber;
    return out;
}

std::size_t TetMesh::memory_bytes() const {
    return positions_.capacity() * sizeof(Vec3) + incident_.capacity() * sizeof(TetId) +
           tets_.capacity() * sizeof(TetRecord) +
           (free_vertices_.capacity() + free_tets_.capacity()) * sizeof(std::uint32_t);
}

int TetMesh::local_index(TetId t, VertexId v) const {
    const auto& tv = tets_[t.index()].vertices;
    for (int i = 0; i < 4; ++i)
        if (tv[i] == v) return i;
    return -1;
}

void TetMesh::glue(TetId t, int i, TetId u, int j) {
    tets_[t.index()].adjacency[i] = pack(u, j);
    tets_[u.index()].adjacency[j] = pack(t, i);
}

std::array<Vec3, 4> TetMesh::corners(TetId t) const {
    const auto& tv = vertices(t);
    return {position(tv[0]), position(tv[1]), position(tv[2]), position(tv[3])};
}

VertexId TetMesh::add_vertex(const Vec3& p) {
    if (!free_vertices_.empty()) {
        const VertexId v = free_vertices_.back();
        free_vertices_.pop_back();
        positions_[v.index()] = p;
        return v;
    }
    positions_.push_back(p);
    incident_.push_back(TetId{});
    return VertexId(positions_.size() - 1);
}

TetId TetMesh::add_tet(const std::array<VertexId, 4>& v, Label label) {
    TetId t;
    if (!free_tets_.empty()) {
        t = free_tets_.back();
        free_tets_.pop_back();
        TetRecord& r = tets_[t.index()];
        r.vertices = v;
        r.label = label;
        r.adjacency = {kUnglued, kUnglued, kUnglued, kUnglued};
    } else {
        t = TetId(tets_.size());
        tets_.push_back({.vertices = v, .adjacency = {kUnglued, kUnglued, kUnglued, kUnglued}, .label = label});
    }
    for (VertexId x : v) incident_[x.index()] = t;
    return t;
}

void TetMesh::remove_tet(TetId t) {
    tets_[t.index()].vertices[0] = VertexId{};
    free_tets_.push_back(t);
}

void TetMesh::remove_vertex(VertexId v) {
    incident_[v.index()] = TetId{};
    free_vertices_.push_back(v);
}

void TetMesh::compact() {
    std::vector<std::uint32_t> vmap(vertex_capacity(), kUnglued), tmap(tet_capacity(), kUnglued);
    std::uint32_t nv = 0, nt = 0;
    for (std::size_t v = 0; v < vertex_capacity(); ++v)
        if (is_alive(VertexId(v))) vmap[v] = nv++;
    for (std::size_t t = 0; t < tet_capacity(); ++t)
        if (is_alive(TetId(t))) tmap[t] = nt++;
    apply_renumbering(vmap, tmap);
}

namespace {

/// The 3 x 21-bit Morton code (bit interleaving) of cell coordinates.
std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    auto spread = [](std::uint64_t v) {
        v &= 0x1fffff;
        v = (v | v << 32) & 0x1f00000000ffffull;
        v = (v | v << 16) & 0x1f0000ff0000ffull;
        v = (v | v << 8) & 0x100f00f00f00f00full;
        v = (v | v << 4) & 0x10c30c30c30c30c3ull;
        v = (v | v << 2) & 0x1249249249249249ull;
        return v;
    };
    return spread(x) | spread(y) << 1 | spread(z) << 2;
}

}  // namespace

std::vector<VertexId> TetMesh::renumber_spatially() {
    // Vertices by the Morton code of their cell in a 2^21 grid over the
    // bounding box (ties: old order), the dummy vertex last.
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
    for_each_vertex([&](VertexId v) {
        if (is_dummy(v)) return;
        lo = lo.cwiseMin(position(v));
        hi = hi.cwiseMax(position(v));
    });
    const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
    const double scale = double((1u << 21) - 1) / extent;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
    keyed.reserve(num_vertices());
    for_each_vertex([&](VertexId v) {
        std::uint64_t code = std::numeric_limits<std::uint64_t>::max();
        if (!is_dummy(v)) {
            const Vec3 c = ((position(v) - lo) * scale).cwiseMax(0.0);
            code = morton_code(std::uint32_t(c.x()), std::uint32_t(c.y()), std::uint32_t(c.z()));
        }
        keyed.emplace_back(code, v.value);
    });
    std::sort(keyed.begin(), keyed.end());
    std::vector<std::uint32_t> vmap(vertex_capacity(), kUnglued);
    for (std::uint32_t i = 0; i < keyed.size(); ++i) vmap[keyed[i].second] = i;

    // Tets by their lowest new vertex (ties: old order).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> tets;
    tets.reserve(num_tets());
    for_each_tet([&](TetId t) {
        std::uint32_t lowest = kUnglued;
        for (VertexId v : vertices(t)) lowest = std::min(lowest, vmap[v.index()]);
        tets.emplace_back(lowest, t.value);
    });
    std::sort(tets.begin(), tets.end());
    std::vector<std::uint32_t> tmap(tet_capacity(), kUnglued);
    for (std::uint32_t i = 0; i < tets.size(); ++i) tmap[tets[i].second] = i;

    apply_renumbering(vmap, tmap);
    std::vector<VertexId> result(vmap.size());
    for (std::size_t v = 0; v < vmap.size(); ++v)
        if (vmap[v] != kUnglued) result[v] = VertexId(vmap[v]);
    return result;
}

void TetMesh::apply_renumbering(const std::vector<std::uint32_t>& vmap, const std::vector<std::uint32_t>& tmap) {
    // The vertex arrays one at a time, each moved into a new one that
    // replaces it; the tet records in place (below): the peak is the mesh
    // plus its largest vertex array, not two meshes.
    const std::size_t nv = num_vertices(), nt = num_tets();
    auto renumbered = [](auto& array, std::size_t n, const std::vector<std::uint32_t>& map, auto&& value) {
        std::remove_reference_t<decltype(array)> out(n);
        for (std::size_t i = 0; i < map.size(); ++i)
            if (map[i] != kUnglued) out[map[i]] = value(array[i]);
        array = std::move(out);
    };
    renumbered(positions_, nv, vmap, [](const Vec3& p) { return p; });
    renumbered(incident_, nv, vmap, [&](TetId t) { return TetId(tmap[t.index()]); });
    // The tet records, the largest array, are permuted in place along the
    // cycles of tmap (a copy would hold the tets twice: t16 refined to 1.3M
    // tets peaked at 335 MB instead of 264). The record picked up from a
    // slot goes to its new index, picking up the one found there, until a
    // free slot (a deleted tet's, or one already emptied) takes it.
    std::vector<bool> picked(tets_.size(), false);
    for (std::size_t i = 0; i < tets_.size(); ++i) {
        if (tmap[i] == kUnglued || picked[i]) continue;
        TetRecord carried = tets_[i];
        picked[i] = true;
        std::size_t to = tmap[i];
        while (tmap[to] != kUnglued && !picked[to]) {
            std::swap(carried, tets_[to]);
            picked[to] = true;
            to = tmap[to];
        }
        tets_[to] = carried;
    }
    tets_.resize(nt);
    tets_.shrink_to_fit();  // (realloc: shrinks in place)
    for (TetRecord& r : tets_) {
        for (auto& v : r.vertices) v = VertexId(vmap[v.index()]);
        for (auto& a : r.adjacency) a = (tmap[a >> 2] << 2) | (a & 3u);
        r.stamp = 0;
    }
    dummy_ = dummy_.valid() && vmap[dummy_.index()] != kUnglued ? VertexId(vmap[dummy_.index()]) : VertexId{};
    free_vertices_.clear();
    free_tets_.clear();
    stamp_ = 0;
}

std::string ValidationReport::summary() const {
    if (ok()) return "valid";
    std::string s = fmt::format("{} problem(s)", num_problems);
    for (const auto& p : problems) s += "\n  " + p;
    if (num_problems > problems.size()) s += fmt::format("\n  ... and {} more", num_problems - problems.size());
    return s;
}

}  // namespace mavr
