// The models a run projects onto and checks against (Faraj et al. 2016,
// sections 3.5 and 4.5): the 1-junctions as polylines (FeatureCurves: the
// feature vertices' curves, exact), and, in a session step (--reference),
// the curves, the MLS model and the creases of the original input instead of
// those of the previous output being remeshed (section 5: a coarse-then-fine
// sequence recovers the input's detail). The run's own MLS model is built by
// the driver (MlsModel::build on its boundary facets).
#pragma once

#include "features/features.hpp"
#include "geometry/feature_curves.hpp"
#include "geometry/mls.hpp"

#include <mavr/remesh.hpp>
#include <mavr/sizing.hpp>

#include <vector>

namespace mavr {

/// The points of the user polylines (--feature-curves, issue 5) whose model
/// is their own points, by polyline id (features::Prepared::curve_geometry).
using features::CurveGeometry;

/// The mesh's 1-junction edges (and tagged user polylines) as curves, the
/// user polylines of `geometry` by their own points.
FeatureCurves feature_curves(const TetMesh& mesh, const EdgeTags* tags, const CurveGeometry& geometry);
/// Forgets the sharp turns of the junctions between voxel staircases (their
/// turns are the voxels').
void forget_staircase_tips(FeatureCurves& curves, const MlsModel& mls);

/// Sessions: the reference's 1-junctions, filed under the label sets the
/// mesh being remeshed uses (the two may name the outside differently); the
/// junctions of the outside alone and the user polylines are the mesh's own.
FeatureCurves reference_feature_curves(const TetMesh& reference, const TetMesh& mesh, const EdgeTags* tags,
                                       const CurveGeometry& geometry);
/// Sessions: the MLS model of the reference's interfaces (and of the mesh's
/// imaginary hull), `auto` projection judged on the reference.
MlsModel reference_mls(const TetMesh& reference, const TetMesh& mesh, const MlsOptions& options);
/// Sessions: the reference's creases, found on the reference itself.
features::Prepared reference_creases(const MeshData& reference, const FeatureOptions& options,
                                     const SizingFunction& target);

}  // namespace mavr
