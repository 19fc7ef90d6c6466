// Cavity replacement: the single mechanism behind every local operation
// (split, collapse, flips). An operation names the tets it removes and the
// tets (vertex tuples + labels) that replace them; `plan` checks, before
// anything changes, that the new tets close the cavity exactly (every new face
// is glued either to another new tet or to the one outer face it replaces), so
// no operation can leave a hole, a duplicated face or a dangling adjacency.
// `apply` then performs the edit. This is the "check fully before changing"
// discipline of CGAL's Tetrahedral_remeshing collapse and of the
// wildmeshing-toolkit's operations, shared by all of them.
#pragma once

#include <mavr/tet_mesh.hpp>

#include <array>
#include <vector>

namespace mavr::ops {

struct NewTet {
    std::array<VertexId, 4> v;
    Label label;
};

struct CavityPlan {
    std::vector<TetId> old_tets;
    std::vector<NewTet> new_tets;
    // Filled by plan(): for each new tet face, its partner, as
    // (new tet index << 2 | face) for new-new gluings, or the outer tet/face.
    struct Link { bool to_new; std::uint32_t tet; int face; };
    std::vector<std::array<Link, 4>> links;

    /// Empties the plan, keeping its buffers: one plan serves many operations.
    void clear() {
        old_tets.clear();
        new_tets.clear();
        links.clear();
    }

    // Scratch of plan_cavity (the faces to match), kept to avoid reallocating.
    struct FaceEntry {
        std::array<VertexId, 3> key;      // sorted
        std::array<VertexId, 3> ordered;  // as the owner sees it (kTetFace order)
        bool is_new;
        std::uint32_t tet;                // new tet index, or outer TetId
        int face;
    };
    std::vector<FaceEntry> faces_;
    std::vector<TetId> sorted_old_;
};

/// Checks that `new_tets` close the cavity of `old_tets` (which must be
/// distinct alive tets) and records the gluings. Returns false, leaving the
/// mesh untouched, when they do not.
bool plan_cavity(const TetMesh& mesh, CavityPlan& plan);

/// Performs a planned replacement; returns the new tets' ids (in order).
/// Vertices that lose all their tets are left alive: callers remove them.
std::vector<TetId> apply_cavity(TetMesh& mesh, const CavityPlan& plan);

}  // namespace mavr::ops
