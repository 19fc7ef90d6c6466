#include "ops/collapse.hpp"

#include "geometry/tet_shape.hpp"
#include "ops/deviation.hpp"

#include <mavr/predicates.hpp>

#include <algorithm>

namespace mavr::ops {

namespace {

// kMoveRule[kind of the moving vertex][kind of the vertex it moves onto]:
// may a vertex of the first kind be merged into one of the second, provided
// S(e) = S(moving) (Table 1)? The moving vertex must never leave its stratum.
constexpr bool kMoveRule[4][4] = {
    //            onto: Corner Feature Surface Volume
    /* Corner  */ {false, false, false, false},  // 0-junctions never move
    /* Feature */ {true, true, false, false},    // along its 1-junction: onto a corner (inclusion) or a feature vertex (similarity)
    /* Surface */ {true, true, true, false},     // along its 2-junction: onto its boundary curves/corners, or another surface vertex
    /* Volume  */ {true, true, true, true},      // anywhere in its material (mixed edges: inclusion)
};

bool may_move_onto(const TetMesh& mesh, const VertexStar& moving, VertexKind km, const VertexStar& onto,
                   VertexKind ko) {
    if (mesh.is_dummy(moving.v) || mesh.is_dummy(onto.v)) return false;
    if (!kMoveRule[dimension(km)][dimension(ko)]) return false;
    const auto* e = moving.find(onto.v);
    if (!e || e->label_mask != moving.full_mask()) return false;  // S(e) = S(moving)
    if (km == VertexKind::Feature && !VertexStar::is_feature_edge(*e)) return false;
    if (km == VertexKind::Surface && (!VertexStar::is_boundary_edge(*e) || VertexStar::is_feature_edge(*e)))
        return false;
    // similarity requires equal label sets; inclusion S(moving) subset of S(onto)
    for (Label l : moving.labels)
        if (!std::binary_search(onto.labels.begin(), onto.labels.end(), l)) return false;
    return true;
}

using Edge = std::array<VertexId, 2>;

// The link conditions (Dey et al. 1999, as used by Faraj et al. 2016 section
// 4.3) below use the stars' O(1) neighbour lookup; nothing is sorted or
// allocated. Lk(a) and Lk(b) always share the ring of ab and its edges, so
// each condition only looks for something shared beyond that.

// Link condition in the closed complex: Lk(a) and Lk(b) meet exactly in
// Lk(ab) (its vertices: the ring of ab; its edges: the ring's edges).
bool link_condition(const TetMesh& mesh, const VertexStar& sa, const VertexStar& sb, const std::vector<VertexId>& ring) {
    std::size_t common = 0;
    for (const auto& n : sb.neighbors)
        if (n.w != sa.v && sa.find(n.w)) ++common;
    if (common != ring.size()) return false;  // a common neighbour off the ring
    auto ring_position = [&](VertexId v) {
        const auto it = std::find(ring.begin(), ring.end(), v);
        return it == ring.end() ? -1 : static_cast<int>(it - ring.begin());
    };
    const int n = static_cast<int>(ring.size());
    // An edge xy of Lk(a) between two ring vertices that are not consecutive
    // on the ring must not be in Lk(b), i.e. no tet (b, x, y, .) without a.
    auto in_link_of_b = [&](VertexId x, VertexId y) {
        for (TetId t : sb.ball)
            if (!mesh.contains(t, sa.v) && mesh.contains(t, x) && mesh.contains(t, y)) return true;
        return false;
    };
    for (TetId t : sa.ball) {
        if (mesh.contains(t, sb.v)) continue;  // the shell: its link edges are ring edges
        const auto& f = kTetFace[mesh.local_index(t, sa.v)];
        for (int k = 0; k < 3; ++k) {
            const VertexId x = mesh.vertex(t, f[k]), y = mesh.vertex(t, f[(k + 1) % 3]);
            const int i = ring_position(x), j = ring_position(y);
            if (i < 0 || j < 0) continue;
            const int d = (i - j + n) % n;
            if (d == 1 || d == n - 1) continue;
            if (in_link_of_b(x, y)) return false;
        }
    }
    return true;
}

// Link condition in the 2-complex of boundary facets (the union of all
// interfaces) and in each interface (label pair) alone: a boundary neighbour
// c shared by a and b must be the third vertex of a boundary facet (a, b, c),
// of the same interface as the facets on ac and bc where both are edges of
// one interface; and the boundary links of a and b share no edge.
bool boundary_link_condition(const VertexStar& sa, const VertexStar& sb) {
    using Interface = std::array<Label, 2>;
    // The moving vertex a on an edge where one interface touches itself
    // (more than two facets, only two labels: two sheets of the same
    // interface kissing along a curve) stays: there the link conditions did
    // not keep the interface's components (ircad_tets_labled, interface 1-65
    // split in two by such a collapse while every condition here held).
    for (const auto& n : sa.neighbors)
        if (n.boundary_facets > 2 && VertexStar::count(n.label_mask) == 2) return false;
    // Does star s have a boundary facet on edge (s.v, c), of interface I
    // (any interface when null), with third vertex `third` (any when invalid)?
    auto has_facet = [](const VertexStar& s, VertexId c, const Interface* I, VertexId third) {
        for (const auto& f : s.boundary_link) {
            if ((I && f.interface != *I) || !f.has(c)) continue;
            if (!third.valid() || f.has(third)) return true;
        }
        return false;
    };
    for (const auto& n : sb.neighbors) {
        if (n.boundary_facets == 0 || n.w == sa.v) continue;
        const auto* m = sa.find(n.w);
        if (!m || m->boundary_facets == 0) continue;
        // c = n.w: (a, b, c) must be a boundary facet (in the union of the
        // interfaces), and every interface of a facet on edge (b, c) that
        // also has a facet on (a, c) must have the facet (a, b, c).
        if (!has_facet(sa, n.w, nullptr, sb.v)) return false;
        for (const auto& f : sb.boundary_link) {
            if (!f.has(n.w)) continue;
            if (has_facet(sa, n.w, &f.interface, VertexId{}) && !has_facet(sa, n.w, &f.interface, sb.v)) return false;
        }
    }
    for (const auto& e : sa.boundary_link)
        for (const auto& g : sb.boundary_link)
            if (e.edge == g.edge) return false;
    return true;
}

// Link condition in the graph of feature edges: a and b share no feature
// neighbour.
bool feature_link_condition(const VertexStar& sa, const VertexStar& sb) {
    for (const auto& n : sb.neighbors) {
        if (!VertexStar::is_feature_edge(n) || n.w == sa.v) continue;
        const auto* m = sa.find(n.w);
        if (m && VertexStar::is_feature_edge(*m)) return false;
    }
    return true;
}

}  // namespace

const char* to_string(CollapseFailure f) {
    switch (f) {
        case CollapseFailure::None: return "none";
        case CollapseFailure::Exclusion: return "exclusion";
        case CollapseFailure::NotEditable: return "not editable";
        case CollapseFailure::EdgeTooLong: return "edge too long";
        case CollapseFailure::LinkCondition: return "link condition";
        case CollapseFailure::BoundaryLink: return "boundary link";
        case CollapseFailure::FeatureLink: return "feature link";
        case CollapseFailure::InvertedTet: return "inverted tet";
        case CollapseFailure::QualityLoss: return "quality loss";
        case CollapseFailure::SurfaceDeviation: return "surface deviation";
        case CollapseFailure::InputDeviation: return "input deviation";
        case CollapseFailure::NotAnEdge: return "not an edge";
    }
    return "?";
}

CollapseKind collapse_kind(const TetMesh& mesh, const VertexStar& sa, VertexKind ka, const VertexStar& sb,
                           VertexKind kb) {
    const bool a_moves = may_move_onto(mesh, sa, ka, sb, kb);
    const bool b_moves = may_move_onto(mesh, sb, kb, sa, ka);
    if (a_moves && b_moves) return ka == kb ? CollapseKind::Midpoint : (dimension(ka) > dimension(kb) ? CollapseKind::OntoB : CollapseKind::OntoA);
    if (a_moves) return CollapseKind::OntoB;
    if (b_moves) return CollapseKind::OntoA;
    return CollapseKind::Impossible;
}

namespace {

// Test 2's limit, in local targets (CollapseLengthLimits says why): by the
// kinds' dimensions da, db of the edge's ends.
double test2_limit(const CollapseLengthLimits& limits, int da, int db) {
    const int volume = dimension(VertexKind::Volume), surface = dimension(VertexKind::Surface);
    if (std::min(da, db) >= surface && std::max(da, db) == volume) return limits.volume;
    if (da == surface && db == surface) return limits.surface;
    return limits.feature;
}

// Test 2 on the balls alone, before any star is built: most short edges are
// refused by it (in the first iterations about 60% of all attempts), and the
// stars, the shell and the link conditions they would need cost several times
// more. The placements tested are those collapse_edge may try from the kinds
// alone, except the one-ring centroid (it needs the stars): equal kinds -> the
// midpoint and both end points (similarity), else the higher-dimensional
// vertex onto the other (inclusion; Table 1 refuses the rest later). So an
// edge whose only passing placement would be the centroid is refused here.
// Only edges of material tets are tested, as in check_placement. The test
// runs while the balls are walked, so a refused edge stops the walk where its
// first too long edge is seen (refusals are most of the attempts on fine
// runs; the ball walks were their main cost).
class LengthPrecheck {
public:
    LengthPrecheck(const OpContext& ctx, VertexId a, int da, VertexId b, int db, double limit)
        : ctx_(ctx), a_(a), b_(b), pa_(ctx.mesh.position(a)), pb_(ctx.mesh.position(b)), mid_(0.5 * (pa_ + pb_)),
          limit_(limit), midpoint_(da == db), a_onto_b_(da >= db), b_onto_a_(db >= da) {}

    /// Scans tet t of the ball of `self` (a or b).
    void scan(TetId t, VertexId self) {
        const TetMesh& mesh = ctx_.mesh;
        if (mesh.label(t) <= 0) return;
        const bool self_is_a = self == a_;
        const VertexId other = self_is_a ? b_ : a_;
        const Vec3& end = self_is_a ? pb_ : pa_;  // self's ring sees self there (or at the midpoint)
        bool& onto = self_is_a ? a_onto_b_ : b_onto_a_;
        for (VertexId w : mesh.vertices(t)) {
            if (w == self || w == other) continue;
            const Vec3& q = mesh.position(w);
            if (midpoint_ && ctx_.longer_than(mid_, q, limit_)) midpoint_ = false;
            if (onto && ctx_.longer_than(end, q, limit_)) onto = false;
        }
    }
    /// Whether a placement the ball of `self` decides (self moved alone or
    /// both to the midpoint) may still pass.
    bool may_pass_moving(VertexId self) const { return midpoint_ || (self == a_ ? a_onto_b_ : b_onto_a_); }
    bool may_pass() const { return midpoint_ || a_onto_b_ || b_onto_a_; }

private:
    const OpContext& ctx_;
    VertexId a_, b_;
    Vec3 pa_, pb_, mid_;
    double limit_;
    bool midpoint_, a_onto_b_, b_onto_a_;
};

// The quality bound of a collapse, min(worst material tet of ball(moving) +
// ball(staying) before, acceptable): a changed tet may drop only while it
// stays acceptable. The worst tet before is looked for only when a new tet
// comes out below `acceptable` (q refused iff q < min(worst, acceptable),
// i.e. iff q < acceptable and q < worst): most collapses never need it.
// Strictly improving (CollapseOptions::strictly_improving): every new tet
// above the worst tet the placement changes, ball(moving) (the shell among
// them) and, when both move, ball(staying): the mesh's sorted qualities then
// rise (leximin), so no sequence of such operations comes back to where it
// started. Both bounds come from the worst tet of each ball, found once.
class QualityBound {
public:
    QualityBound(const OpContext& ctx, const VertexStar& sa, const VertexStar& sb, bool strictly_improving)
        : ctx_(ctx), sa_(sa), sb_(sb), acceptable_(ctx.quality.acceptable), strict_(strictly_improving) {}
    /// Whether a new material tet of quality q refuses the placement in which
    /// `moving` vanishes (and, with `both_move`, the other vertex moves).
    bool refuses(double q, const VertexStar& moving, bool both_move) {
        if (!strict_) return q < acceptable_ && q < std::min(worst(sa_, worst_a_), worst(sb_, worst_b_));
        const bool a_moves = &moving == &sa_;
        double changed = a_moves ? worst(sa_, worst_a_) : worst(sb_, worst_b_);
        if (both_move) changed = std::min(changed, a_moves ? worst(sb_, worst_b_) : worst(sa_, worst_a_));
        return q <= changed;
    }

private:
    double worst(const VertexStar& s, std::optional<double>& cached) const {
        if (!cached) cached = worst_material_quality(ctx_.mesh, s.ball);
        return *cached;
    }
    const OpContext& ctx_;
    const VertexStar& sa_;
    const VertexStar& sb_;
    double acceptable_;
    bool strict_;
    std::optional<double> worst_a_, worst_b_;
};

// One placement of a collapse: `moving` disappears into `staying`, which ends
// at p; with `both_move` (a midpoint) the other tets of ball(staying) see the
// new position too. Checks tests 1 and 2 and the quality bound. `shell` is
// sorted. The unchanged tets of ball(staying) were part of "before", so they
// never decide and are not evaluated.
CollapseFailure check_placement(OpContext& ctx, const VertexStar& moving, const VertexStar& staying,
                                const std::vector<TetId>& shell, const Vec3& p, bool both_move,
                                const CollapseOptions& options, QualityBound& quality, double limit) {
    TetMesh& mesh = ctx.mesh;
    const VertexId a = moving.v, b = staying.v;
    for (TetId t : moving.ball)
        if (!ctx.editable(t)) return CollapseFailure::NotEditable;
    if (both_move)
        for (TetId t : staying.ball)
            if (!ctx.editable(t)) return CollapseFailure::NotEditable;

    // Test 2: new edges from p to the one-rings no longer than 4/3 l. Only
    // edges of material tets count (as CGAL's are_edge_lengths_valid skips
    // edges outside the complex): imaginary tets only have to stay valid.
    if (options.check_edge_length) {
        auto too_long_ring = [&](const VertexStar& s, VertexId other) {
            std::uint32_t material = 0;  // bits of S(v) that are materials (> 0)
            for (std::size_t k = 0; k < s.labels.size() && k < 32; ++k)
                if (s.labels[k] > 0) material |= 1u << k;
            for (const auto& n : s.neighbors)
                if (n.w != other && (n.label_mask & material) && ctx.longer_than(p, mesh.position(n.w), limit)) return true;
            return false;
        };
        if (too_long_ring(moving, b) || (both_move && too_long_ring(staying, a))) return CollapseFailure::EdgeTooLong;
    }

    // Fidelity: where a boundary vertex vanishes, the interface around p
    // must still pass near it (ops/deviation.hpp). Around p: the facets of
    // both stars but those of the shell.
    if (ctx.deviation.collapse && !moving.boundary_link.empty()) {
        const double limit = *ctx.deviation.collapse * ctx.size_at(p);
        auto kept_near = [&](const Vec3& x) {
            return near_moved_fan(mesh, moving, p, b, x, limit) || near_moved_fan(mesh, staying, p, a, x, limit);
        };
        if (!kept_near(mesh.position(a)) || (both_move && !kept_near(mesh.position(b))))
            return CollapseFailure::SurfaceDeviation;
    }

    // Geometry (test 1 and quality): the tets of ball(a) outside the shell get
    // a -> b at p; with a midpoint collapse, the tets of ball(b) outside the
    // shell move too. Dummy tets only need the combinatorics.
    auto in_shell = [&](TetId t) { return std::binary_search(shell.begin(), shell.end(), t); };
    auto pos = [&](VertexId v) { return v == a || v == b ? p : mesh.position(v); };
    auto check_tet = [&](const std::array<VertexId, 4>& v, Label label) {
        const Vec3 q0 = pos(v[0]), q1 = pos(v[1]), q2 = pos(v[2]), q3 = pos(v[3]);
        if (orient3d(q0, q1, q2, q3) <= 0) return CollapseFailure::InvertedTet;
        if (label > 0 && quality.refuses(min_sin_dihedral(q0, q1, q2, q3), moving, both_move))
            return CollapseFailure::QualityLoss;
        return CollapseFailure::None;
    };
    for (TetId t : moving.ball) {
        if (mesh.is_dummy(t) || in_shell(t)) continue;
        auto v = mesh.vertices(t);
        v[mesh.local_index(t, a)] = b;
        if (const CollapseFailure f = check_tet(v, mesh.label(t)); f != CollapseFailure::None) return f;
    }
    if (both_move)
        for (TetId t : staying.ball)
            if (!mesh.is_dummy(t) && !in_shell(t))
                if (const CollapseFailure f = check_tet(mesh.vertices(t), mesh.label(t)); f != CollapseFailure::None)
                    return f;

    // Fidelity to the input (last: the dearest test).
    if (ctx.deviation.collapse_input && ctx.mls && !moving.boundary_link.empty() &&
        !keeps_input_near(mesh, *ctx.mls, moving, staying, p, *ctx.deviation.collapse_input * ctx.size_at(p),
                          ctx.sample_scratch, ctx.patch_scratch))
        return CollapseFailure::InputDeviation;
    return CollapseFailure::None;
}

// Applies a checked collapse of `moving` into `staying` in place: the shell
// tets go, the two outer neighbours of each (across its faces without a and
// without b) are glued to each other, and the other tets of ball(moving) get
// staying for moving (same local index: their orientation is the one test 1
// checked). The link conditions make this a valid complex (Dey et al. 1999).
void apply_collapse(TetMesh& mesh, const VertexStar& moving, VertexId staying, const std::vector<TetId>& shell) {
    const VertexId a = moving.v, b = staying;
    for (TetId s : shell) {
        const int ia = mesh.local_index(s, a), ib = mesh.local_index(s, b);
        const TetId na = mesh.neighbor(s, ia), nb = mesh.neighbor(s, ib);
        const int ja = mesh.mirror_face(s, ia), jb = mesh.mirror_face(s, ib);
        mesh.glue(na, ja, nb, jb);
        for (const int i : kTetFace[ia]) mesh.set_incident_tet(mesh.vertex(s, i), na);  // b and the two ring vertices
    }
    for (TetId t : moving.ball)
        if (!std::binary_search(shell.begin(), shell.end(), t)) mesh.set_vertex(t, mesh.local_index(t, a), b);
    for (TetId s : shell) mesh.remove_tet(s);
    mesh.remove_vertex(a);
}

}  // namespace

CollapseFailure collapse_edge(OpContext& ctx, VertexId a, VertexId b, const CollapseOptions& options,
                              VertexId* survivor) {
    TetMesh& mesh = ctx.mesh;
    // Table 1 on the kinds alone first: most refusals need no star.
    const int da = dimension(ctx.kind(a)), db = dimension(ctx.kind(b));
    if (mesh.is_dummy(a) || mesh.is_dummy(b) || (!kMoveRule[da][db] && !kMoveRule[db][da]))
        return CollapseFailure::Exclusion;
    VertexStar* pa = &ctx.scratch[0];
    VertexStar* pb = &ctx.scratch[1];
    pa->v = a;
    pb->v = b;
    // Test 2's precheck, while the balls of the vertices that may move are
    // walked: with different kinds only the higher-dimensional one's, first;
    // the other is walked once the precheck passes (about half of the
    // refusals are such pairs, e.g. a surface vertex next to a feature curve).
    // The mover's walk stops once the placements its ball decides fail, the
    // other's once every placement does; a walk stopped short is done again
    // in full only when the precheck passes after all.
    VertexStar* mover = db > da ? pb : pa;
    VertexStar* other = mover == pa ? pb : pa;
    const double limit = test2_limit(ctx.length_limits, da, db);
    LengthPrecheck length(ctx, a, da, b, db, limit);
    const bool precheck = options.check_edge_length;
    TetId start;  // a tet of edge ab, where its shell starts: the first of the mover's ball
    const bool mover_complete = mesh.walk_vertex_ball(mover->v, mover->ball, [&](TetId t) {
        if (!start.valid() && mesh.contains(t, other->v)) start = t;
        if (!precheck) return true;
        length.scan(t, mover->v);
        return length.may_pass_moving(mover->v);
    });
    auto refused = [&] { return start.valid() || mesh.find_edge(a, b).valid() ? CollapseFailure::EdgeTooLong : CollapseFailure::NotAnEdge; };
    if (precheck && !length.may_pass()) return refused();
    const bool other_complete = mesh.walk_vertex_ball(other->v, other->ball, [&](TetId t) {
        if (!precheck || da != db) return true;
        length.scan(t, other->v);
        return length.may_pass();
    });
    if (precheck && !length.may_pass()) return refused();
    if (!mover_complete) mesh.vertex_ball(mover->v, mover->ball);
    if (!other_complete) mesh.vertex_ball(other->v, other->ball);
    if (!start.valid()) {
        const auto shared = std::find_if(mover->ball.begin(), mover->ball.end(), [&](TetId t) { return mesh.contains(t, other->v); });
        if (shared == mover->ball.end()) return CollapseFailure::NotAnEdge;
        start = *shared;
    }
    complete_star(mesh, *pa, ctx.tags);
    complete_star(mesh, *pb, ctx.tags);
    CollapseKind kind = collapse_kind(mesh, *pa, ctx.kind(a), *pb, ctx.kind(b));
    if (kind == CollapseKind::Impossible) return CollapseFailure::Exclusion;
    if (kind == CollapseKind::OntoA) {  // normalise: a is the vertex that disappears
        std::swap(a, b);
        std::swap(pa, pb);
        kind = CollapseKind::OntoB;
    }
    const VertexStar& sa = *pa;
    const VertexStar& sb = *pb;

    // Topology: link conditions in the complex, the boundary and the features
    // (symmetric in a and b, so shared by every placement).
    std::vector<TetId> shell;
    std::vector<VertexId> ring;
    mesh.edge_shell(a, b, start, shell, &ring);
    if (!link_condition(mesh, sa, sb, ring)) return CollapseFailure::LinkCondition;
    if (ctx.kind(a) != VertexKind::Volume && !boundary_link_condition(sa, sb)) return CollapseFailure::BoundaryLink;
    if (ctx.kind(a) == VertexKind::Feature && !feature_link_condition(sa, sb)) return CollapseFailure::FeatureLink;
    std::sort(shell.begin(), shell.end());

    // Placements. Inclusion: onto the lower-dimensional vertex. Similarity:
    // the midpoint (Table 1), and when the midpoint fails its geometric tests,
    // for two volume vertices the centroid of their joint one-ring (the
    // collapse and the smoothing it is followed by, in one step: where the
    // midpoint would leave a tet below the quality bound, the centroid often
    // does not), then either end point: all are similarity collapses (same
    // kind, same labels), and trying them removes many short edges the
    // midpoint cannot.
    struct Placement { const VertexStar* moving; const VertexStar* staying; bool both_move; Vec3 p; };
    std::array<Placement, 4> placements;
    int count = 0;
    if (kind != CollapseKind::Midpoint) {
        placements[count++] = {&sa, &sb, false, mesh.position(b)};
    } else {
        placements[count++] = {&sa, &sb, true, 0.5 * (mesh.position(a) + mesh.position(b))};
        if (ctx.kind(a) == VertexKind::Volume && ctx.kind(b) == VertexKind::Volume) {
            Vec3 sum = Vec3::Zero();
            int n = 0;
            for (const VertexStar* s : {&sa, &sb})
                for (const auto& nb : s->neighbors)
                    if (nb.w != a && nb.w != b && !mesh.is_dummy(nb.w) && (s == &sa || !sa.find(nb.w))) {
                        sum += mesh.position(nb.w);
                        ++n;
                    }
            if (n > 0) placements[count++] = {&sa, &sb, true, sum / n};
        }
        placements[count++] = {&sa, &sb, false, mesh.position(b)};
        placements[count++] = {&sb, &sa, false, mesh.position(a)};
    }
    QualityBound quality(ctx, sa, sb, options.strictly_improving);
    CollapseFailure first_failure = CollapseFailure::None;
    for (int k = 0; k < count; ++k) {
        const auto& [moving, staying, both_move, p] = placements[k];
        const CollapseFailure f = check_placement(ctx, *moving, *staying, shell, p, both_move, options, quality, limit);
        if (f == CollapseFailure::None) {
            const VertexId gone = moving->v, kept = staying->v;
            if (ctx.tags && !ctx.tags->empty())  // tagged edges (gone, x) become (kept, x); (gone, kept) disappears
                for (const auto& n : moving->neighbors)
                    if (n.tag != 0) {
                        ctx.tags->erase(gone, n.w);
                        if (n.w != kept) ctx.tags->set(kept, n.w, n.tag);
                    }
            apply_collapse(mesh, *moving, kept, shell);
            mesh.set_position(kept, p);
            if (survivor) *survivor = kept;
            return CollapseFailure::None;
        }
        if (k == 0) first_failure = f;
    }
    return first_failure;
}

}  // namespace mavr::ops
