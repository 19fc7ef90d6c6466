// The feature pre-process of the remesher and the export of the preserved
// features (issue 5).
#include "features/features.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

namespace mavr::features {

namespace {

using Edge = std::array<VertexId, 2>;

// Vertices where a polyline turns by more than `angle` degrees: a 1-junction
// vertex slides along its curve and would cut such a tip off, so they are
// kept as corners.
void sharp_turns(const TetMesh& mesh, const std::vector<VertexId>& chain, double angle, std::vector<VertexId>& out) {
    const bool closed = chain.size() > 3 && chain.front() == chain.back();
    const std::size_t n = closed ? chain.size() - 1 : chain.size();
    const double limit = std::cos(angle * 3.14159265358979323846 / 180.0);
    for (std::size_t i = closed ? 0 : 1; i + (closed ? 0 : 1) < n; ++i) {
        const Vec3& p = mesh.position(chain[(i + n - 1) % n]);
        const Vec3& q = mesh.position(chain[i]);
        const Vec3& r = mesh.position(chain[(i + 1) % n]);
        const Vec3 u = q - p, w = r - q;
        if (u.norm() > 0 && w.norm() > 0 && u.dot(w) < limit * u.norm() * w.norm()) out.push_back(chain[i]);
    }
}

FeaturePolyline to_polyline(const TetMesh& mesh, const std::vector<VertexId>& chain, Label ref) {
    FeaturePolyline p;
    p.ref = ref;
    for (VertexId v : chain) p.points.push_back(mesh.position(v));
    return p;
}

// Polylines of a set of tagged edges (one per polyline id).
std::vector<std::vector<VertexId>> tagged_chains(const EdgeTags& tags, std::vector<std::int32_t>* ids) {
    std::map<std::int32_t, std::vector<Edge>> by_id;
    tags.for_each([&](VertexId a, VertexId b, std::int32_t id) { by_id[id].push_back({a, b}); });
    std::vector<std::vector<VertexId>> out;
    for (const auto& [id, edges] : by_id) {
        OuterBoundary none;
        auto chains = region_border_chains(none, {}, edges);
        for (auto& c : chains) {
            out.push_back(std::move(c));
            if (ids) ids->push_back(id);
        }
    }
    return out;
}

// --features auto (the default) keeps the creases found by angle only where
// they look like the edges of a piecewise smooth boundary (a box, a machined
// part, the border of an image): every crease edge bounds a region and no
// polyline turns sharply. On faceted scans and low-poly surfaces the creases
// are open scratches and zig-zags, and keeping them forces slivers
// (octopus-low at angle 40: 112 of 392 crease edges open, 48 sharp turns on
// 222 polylines, minimum dihedral 2.6-6.5 degrees instead of 22-30).
// Measured at angle 40: kept on quadDomainCube and cleaver_spheres_argmax (the
// image box: interface Hausdorff at 2 / 4 voxels 2.18e-2 / 4.67e-2 -> 6.1e-3 /
// 6.0e-3 and 2.31e-2 / 3.98e-2 -> 2.10e-2 / 2.36e-2), tinyBoxt and t16 (2x:
// 1.90e-2 -> 6.8e-3, 1x: 1.98e-2 -> 1.12e-2), minimum dihedral 29.6-30 (the
// argmax image 25.1-25.8); not kept on octopus-low, cgal_elephant, ircad,
// hand (its wrist cut is an open crease); cleaver_spheres (2 open edges, 3
// sharp turns: all kept, its 0.5x run fell from 30.0 to 21.6 degrees) is
// repaired first (repair_crease_network below).
// A voxel staircase can pass both (its steps are closed creases meeting at
// junctions): its polylines are one or two edges long (totalseg: 15275 crease
// edges on 11044 polylines), a box's are long (quadDomainCube 336 on 12, t16
// 216 on 21), so at least 4 edges per polyline are asked for too, or
// polylines that are long for the target: a staircase's steps are a voxel or
// two, never several targets, where a coarse box's edges are one mesh edge
// each (mmg_cube, 12 tets: 16 crease edges on 12 polylines; refused, the box
// came out rounded, 15-24% of its diagonal off at 0.1x-1x).
constexpr double kLongPolyline = 3.0;  // mean polyline length, in local targets

bool looks_piecewise_smooth(std::size_t crease_edges, std::size_t open, std::size_t turns, std::size_t chains,
                            double mean_chain_targets) {
    return chains > 0 && open == 0 && turns == 0 &&
           (crease_edges >= 4 * chains || mean_chain_targets >= kLongPolyline);
}

// The mean length of the polylines, each edge measured in its local target.
double mean_chain_targets(const TetMesh& mesh, const std::vector<std::vector<VertexId>>& chains,
                          const std::function<double(const Vec3&)>& target) {
    if (chains.empty() || !target) return 0.0;  // no target: no scale to judge by
    double total = 0.0;
    for (const auto& c : chains)
        for (std::size_t k = 0; k + 1 < c.size(); ++k) {
            const Vec3 &p = mesh.position(c[k]), &q = mesh.position(c[k + 1]);
            total += (p - q).norm() / target(0.5 * (p + q));
        }
    return total / static_cast<double>(chains.size());
}

// --features auto on a network that is nearly clean: a box whose faces a
// Cleaver mesh dents at a few vertices (cleaver_spheres: 101 crease edges, the
// 96 of the cube's 12 edges and 5 around three dents, which make 2 open
// crease edges and 3 sharp turns) keeps its clean polylines. The open
// creases and the polylines that turn sharply are dropped and the rest judged
// again (a few rounds: the creases inside a dropped loop become open); kept
// when at least this fraction of the crease edges remains, so a faceted
// surface, whose creases are mostly such scratches, keeps none.
constexpr double kRepairKept = 0.9;
constexpr int kRepairRounds = 3;

// Drops from `creases` (sorted) the open ones and the edges of the chains with
// a sharp turn; returns whether any was dropped.
bool repair_crease_network(const TetMesh& mesh, std::vector<Edge>& creases, const std::vector<Edge>& open,
                           const std::vector<std::vector<VertexId>>& chains, double turn_angle) {
    std::vector<Edge> dropped = open;
    std::vector<VertexId> turns;
    for (const auto& c : chains) {
        turns.clear();
        sharp_turns(mesh, c, turn_angle, turns);
        if (turns.empty()) continue;
        for (std::size_t k = 0; k + 1 < c.size(); ++k) dropped.push_back({std::min(c[k], c[k + 1]), std::max(c[k], c[k + 1])});
    }
    std::sort(dropped.begin(), dropped.end());  // creases and open creases are (low, high) already
    return std::erase_if(creases, [&](const Edge& e) { return std::binary_search(dropped.begin(), dropped.end(), e); }) > 0;
}

// Creases of the outer boundary (angle, VSA, or auto): segment it, then label
// the imaginary tets by region; the region borders become feature polylines
// (their sharp turns corners) and the open creases tagged polylines. A mesh
// without imaginary layer (its boundary self-intersects: TetGen refuses it)
// has no imaginary tets to label: its creases, found on the facets next to the
// dummy tets, all become tagged polylines (selfintersecting_ring: the bar's
// edges, rounded by the MLS surface without them).
void detect_creases(TetMesh& mesh, const FeatureOptions& options, const std::function<double(const Vec3&)>& target,
                    Prepared& out, std::vector<VertexId>& frozen, std::vector<std::string>& notes) {
    OuterBoundary boundary = outer_boundary(mesh);
    const bool layer = boundary.size() > 0;
    if (!layer) boundary = outer_boundary(mesh, OuterSide::Dummy);
    if (boundary.size() == 0) {
        notes.push_back("no outer boundary: no crease detection");
        return;
    }
    const bool automatic = options.detection == FeatureDetection::Auto;
    std::vector<int> region;
    std::string how;
    std::vector<Edge> creases = crease_edges(boundary, options.angle);
    const std::size_t pruned = prune_short_creases(mesh, creases, target, options.min_crease_length);
    if (automatic && creases.empty()) {
        notes.push_back(fmt::format("creases by auto, angle {:g}: none found", options.angle));
        return;
    }
    if (options.detection != FeatureDetection::Vsa) {
        region = segment_by_creases(boundary, creases);
        how = fmt::format("{} {:g}", automatic ? "auto, angle" : "angle", options.angle);
    } else {
        VsaOptions vsa;
        vsa.proxies = options.vsa_proxies;
        if (options.vsa_error > 0) vsa.error = options.vsa_error;
        vsa.merge_angle = options.angle;
        const VsaResult r = segment_vsa(boundary, vsa);
        region = r.region;
        how = fmt::format("VSA {} proxies (L2,1 error {:.4f}), merged below {:g} deg", r.proxies, r.error, options.angle);
    }
    const double turn_angle = options.angle > 0 ? options.angle : 40.0;
    std::vector<Edge> open;
    std::vector<std::vector<VertexId>> chains;
    std::vector<VertexId> turns;
    auto analyse = [&] {  // open creases, polylines and their sharp turns of `region` and `creases`
        open.clear();
        if (options.keep_open_creases)  // VSA borders are closed: the open creases are added as tagged polylines
            open = open_creases(boundary, region, creases);
        chains = region_border_chains(boundary, region, open);
        turns.clear();
        for (const auto& c : chains) sharp_turns(mesh, c, turn_angle, turns);
    };
    analyse();
    std::string repaired;
    if (automatic) {
        auto clean = [&] {
            return looks_piecewise_smooth(creases.size(), open.size(), turns.size(), chains.size(),
                                          mean_chain_targets(mesh, chains, target));
        };
        const std::string found = fmt::format("{} of them bounding no region, {} sharp turns on {} polylines",
                                              open.size(), turns.size(), chains.size());
        const std::size_t all = creases.size();
        // a few rounds: a dropped loop can leave its spokes open
        for (int round = 0; !clean() && round < kRepairRounds && repair_crease_network(mesh, creases, open, chains, turn_angle);
             ++round) {
            region = segment_by_creases(boundary, creases);
            analyse();
        }
        if (!clean() || static_cast<double>(creases.size()) < kRepairKept * static_cast<double>(all)) {
            notes.push_back(fmt::format("creases by {}: none kept ({} crease edges, {}: not the edges of a piecewise "
                                        "smooth boundary; --features angle keeps them)",
                                        how, all, found));
            return;
        }
        if (creases.size() < all)
            repaired = fmt::format(" kept of {} found ({}: the {} of the open creases and of the polylines that turn "
                                   "sharply dropped)",
                                   all, found, all - creases.size());
    }
    for (const auto& c : chains) {
        out.input_features.polylines.push_back(to_polyline(mesh, c, 0));
        if (options.freeze_vertices) frozen.insert(frozen.end(), c.begin(), c.end());
        if (c.front() != c.back()) {
            out.input_features.corners.push_back(mesh.position(c.front()));
            out.input_features.corners.push_back(mesh.position(c.back()));
        }
    }
    out.creases_kept = true;
    out.corners.insert(out.corners.end(), turns.begin(), turns.end());
    const int regions = region_count(region);
    LabellingStats stats;
    if (!layer) {
        std::vector<Edge> tagged = open;
        for (const auto& c : chains)
            for (std::size_t k = 0; k + 1 < c.size(); ++k) tagged.push_back({c[k], c[k + 1]});
        tag_polylines(tagged, {}, turns, out.tags);
    } else {
        if (regions > 1) stats = label_imaginary_tets(mesh, boundary, region);
        if (!open.empty()) tag_polylines(open, {}, {}, out.tags);
    }
    notes.push_back(fmt::format("creases by {}: {} regions, {} feature polylines ({} crease edges{}, {} open crease edges "
                                "tagged, {} sharp turns made corners, {} crease edges of pieces shorter than "
                                "{:g} target lengths dropped), {}",
                                how, regions, chains.size(), creases.size(), repaired, open.size(), turns.size(), pruned,
                                options.min_crease_length,
                                layer ? fmt::format("{} imaginary critical edges split, {} imaginary tets labelled, {} "
                                                    "boundary vertices with a spurious label",
                                                    stats.critical_edges_split, stats.tets_labelled, stats.spurious_vertices)
                                      : std::string("no imaginary layer: all of them tagged polylines")));
}

}  // namespace

Prepared prepare_features(TetMesh& mesh, const MeshData& data, const FeatureOptions& options,
                          const std::function<double(const Vec3&)>& target) {
    Prepared out;
    std::vector<std::string> notes;
    std::vector<VertexId> frozen;

    if (options.detection != FeatureDetection::None) detect_creases(mesh, options, target, out, frozen, notes);

    // User polylines and corners.
    std::vector<Edge> user_edges;
    std::vector<Label> user_refs;
    auto check_edge = [&](VertexId a, VertexId b, const std::string& where) {
        if (a == b || !mesh.find_edge(a, b).valid())
            throw Error(fmt::format("{}: vertices {} and {} are not joined by an edge of the mesh", where, a.value + 1,
                                    b.value + 1));
    };
    if (options.use_input_features) {
        for (std::size_t i = 0; i < data.edges.size(); ++i) {
            const VertexId a(data.edges[i][0]), b(data.edges[i][1]);
            check_edge(a, b, fmt::format("input Edges: edge {}", i + 1));
            user_edges.push_back({a, b});
            user_refs.push_back(i < data.edge_labels.size() ? data.edge_labels[i] : 0);
        }
        for (auto v : data.corners) out.corners.push_back(VertexId(v));
        for (auto v : data.required_vertices) out.corners.push_back(VertexId(v));
        notes.push_back(fmt::format("input sections: {} edges, {} corners, {} required vertices", data.edges.size(),
                                    data.corners.size(), data.required_vertices.size()));
    }
    std::map<Label, std::vector<Vec3>> file_geometry;  // reference of a file polyline -> its points
    if (!options.curves.empty()) {
        const double turn = options.angle > 0 ? options.angle : 40.0;
        EmbeddedPolylines e = embed_polylines(mesh, options.curves, turn, out.tags);
        user_edges.insert(user_edges.end(), e.edges.begin(), e.edges.end());
        user_refs.insert(user_refs.end(), e.refs.begin(), e.refs.end());
        out.corners.insert(out.corners.end(), e.corners.begin(), e.corners.end());
        out.corners.insert(out.corners.end(), e.turns.begin(), e.turns.end());
        if (options.freeze_vertices) frozen.insert(frozen.end(), e.points.begin(), e.points.end());
        file_geometry = std::move(e.geometry);
        const std::string& src = options.curves.source.empty() ? std::string("feature curves") : options.curves.source;
        std::string note = fmt::format("{}: {} polylines, {} corners", src, options.curves.polylines.size(),
                                       options.curves.corners.size());
        if (e.on_faces + e.on_edges + e.snapped > 0)
            note += fmt::format(" ({} points inserted in facets, {} on edges, {} at a vertex moved onto them, {} chain "
                                "edges, {} vertices where the curve crosses an edge, {} vertices next to a crossing moved onto "
                                "the curve instead, {} shortest paths, {} of their vertices moved onto the curve, up to "
                                "{:g} left{})",
                                e.on_faces, e.on_edges, e.snapped, e.path_edges, e.crossings, e.snapped_crossings,
                                e.cut_fallbacks, e.moved,
                                e.left_distance,
                                e.projected ? fmt::format(", {} put on the surface up to {:g} from their point: at "
                                                          "the point a tet would invert",
                                                          e.projected, e.projected_distance)
                                            : std::string());
        notes.push_back(note);
    }
    if (!user_edges.empty()) {
        EdgeTags user;
        tag_polylines(user_edges, user_refs, out.corners, user);
        std::int32_t offset = 0;
        out.tags.for_each([&](VertexId, VertexId, std::int32_t id) { offset = std::max(offset, id); });
        std::map<std::int32_t, Label> ref_of;  // polyline id -> reference
        for (std::size_t i = 0; i < user_edges.size(); ++i) ref_of[user.get(user_edges[i][0], user_edges[i][1])] = user_refs[i];
        std::vector<std::int32_t> ids;
        const auto chains = tagged_chains(user, &ids);
        user.for_each([&](VertexId a, VertexId b, std::int32_t id) { out.tags.set(a, b, id + offset); });
        for (std::size_t c = 0; c < chains.size(); ++c) {
            out.input_features.polylines.push_back(to_polyline(mesh, chains[c], ids[c]));
            const auto g = file_geometry.find(ref_of[ids[c]]);
            if (g != file_geometry.end()) {  // a file polyline: its turns and frozen points are the user's points
                out.curve_geometry[ids[c] + offset] = g->second;
                continue;
            }
            sharp_turns(mesh, chains[c], options.angle > 0 ? options.angle : 40.0, out.corners);
            if (options.freeze_vertices) frozen.insert(frozen.end(), chains[c].begin(), chains[c].end());
        }
    }
    for (VertexId v : out.corners) out.input_features.corners.push_back(mesh.position(v));
    out.corners.insert(out.corners.end(), frozen.begin(), frozen.end());
    std::sort(out.corners.begin(), out.corners.end());
    out.corners.erase(std::unique(out.corners.begin(), out.corners.end()), out.corners.end());
    if (options.freeze_vertices) notes.push_back(fmt::format("{} feature vertices frozen", frozen.size()));
    for (std::size_t i = 0; i < notes.size(); ++i) out.summary += (i ? "; " : "") + notes[i];
    return out;
}

void apply_corners(const Prepared& prepared, std::vector<VertexKind>& kinds) {
    for (VertexId v : prepared.corners)
        if (v.index() < kinds.size()) kinds[v.index()] = VertexKind::Corner;
}

void export_features(const TetMesh& mesh, const std::vector<VertexKind>& kinds, const EdgeTags& tags,
                     const std::vector<VertexId>& user_corners, const std::vector<std::uint32_t>& vertex_map,
                     MeshData& out) {
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    auto exported = [&](VertexId v) { return v.index() < vertex_map.size() && vertex_map[v.index()] != kNone; };
    std::int32_t max_tag = 0;
    tags.for_each([&](VertexId, VertexId, std::int32_t id) { max_tag = std::max(max_tag, id); });
    std::map<std::vector<Label>, Label> junction_ref;  // label sets of material junctions -> reference
    std::vector<bool> on_feature(mesh.vertex_capacity(), false);
    VertexStar star;
    std::vector<Label> labels;
    std::vector<std::pair<std::array<std::uint32_t, 2>, Label>> edges;
    mesh.for_each_vertex([&](VertexId v) {
        if (mesh.is_dummy(v) || !exported(v)) return;
        build_star(mesh, v, star, &tags);
        for (const auto& n : star.neighbors) {
            if (n.w < v || mesh.is_dummy(n.w) || !exported(n.w) || !VertexStar::is_feature_edge(n)) continue;
            Label ref;
            if (n.tag != 0) {
                ref = n.tag;
            } else {
                labels.clear();
                for (std::size_t k = 0; k < star.labels.size(); ++k)
                    if (n.label_mask & (1u << k)) labels.push_back(star.labels[k]);
                if (!std::any_of(labels.begin(), labels.end(), is_material_label)) continue;
                const auto [it, inserted] =
                    junction_ref.try_emplace(labels, max_tag + 1 + static_cast<Label>(junction_ref.size()));
                ref = it->second;
            }
            edges.push_back({{vertex_map[v.index()], vertex_map[n.w.index()]}, ref});
            on_feature[v.index()] = on_feature[n.w.index()] = true;
        }
    });
    std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) { return std::tie(x.second, x.first) < std::tie(y.second, y.first); });
    for (const auto& [e, ref] : edges) {
        out.edges.push_back(e);
        out.edge_labels.push_back(ref);
    }
    std::vector<std::uint32_t> corners;
    mesh.for_each_vertex([&](VertexId v) {
        if (!mesh.is_dummy(v) && exported(v) && on_feature[v.index()] && kinds[v.index()] == VertexKind::Corner)
            corners.push_back(vertex_map[v.index()]);
    });
    for (VertexId v : user_corners)
        if (mesh.is_alive(v) && exported(v)) corners.push_back(vertex_map[v.index()]);
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    out.corners = std::move(corners);
}

}  // namespace mavr::features
