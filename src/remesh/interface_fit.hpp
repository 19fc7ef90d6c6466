// Pulling the interfaces onto the parts of the input they miss: the other
// side of the fit.
//
// The loop's moves put every boundary vertex on the nearest point of the
// input's MLS surface (or 1-junction curve). That makes the mesh close to the
// input, not the input close to the mesh: a part of the input the current
// interface does not reach (a small material a coarse step of a session
// reduced to a few tets, a tip, a point where a 1-junction curve turns) is the
// nearest point of no vertex and stays missing, which is what the Hausdorff
// distance measures. This pass looks from the input's side: every MLS sample
// of an interface farther than a fraction of the local target from the
// mesh's interface of the same labels pulls the nearest vertex of the closest
// interface facet onto the model at the sample (the MLS surface, or the
// vertex's curve), farthest samples first, each vertex at most once, through
// the smoothing's checked move (no tet inverts, the quality bound holds).
#pragma once

#include "ops/context.hpp"

namespace mavr {

struct InterfaceFitOptions {
    /// A sample pulls when it is farther than this times the local target
    /// from the mesh's interface (the chordal error of a smooth interface at
    /// the target is a few percent of it).
    double threshold = 0.25;
    /// The vertex pulled must be within this times the sample's distance of
    /// the interface's closest point.
    double reach = 1.0;
};

/// One pass; returns the number of vertices moved. Needs ctx.mls (nothing
/// to do without it).
std::size_t fit_interfaces_to_samples(ops::OpContext& ctx, const InterfaceFitOptions& options = {});

}  // namespace mavr
