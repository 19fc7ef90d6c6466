// Internals of the MLS model (mls.hpp), shared by mls.cpp (model, staircase
// test), mls_sampling.cpp (sampling of the boundary facets) and
// mls_projection.cpp (PSS and HPSS projection operators).
#pragma once

#include "geometry/mls.hpp"
#include "geometry/point_grid.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace mavr::detail {

/// The oriented point samples of one interface, in no particular order.
struct InterfaceSamples {
    InterfaceKey key;
    std::vector<Vec3> positions;
    std::vector<Eigen::Vector3f> normals;  ///< unit, lo -> hi
    double spacing = 0.0;                   ///< target sample spacing used
};

struct SamplingParams {
    double spacing_factor = 0.5;  ///< MlsOptions::sample_spacing
    bool phong = false;           ///< lift interior samples (HPSS)
};

/// The key with lo <= hi (a facet or query may name the labels either way).
InterfaceKey normalized(InterfaceKey key);

/// Samples every interface of `facets`; the result is sorted by key. Throws
/// Error for a facet with an out-of-range vertex index.
std::vector<InterfaceSamples> sample_interfaces(const std::vector<Vec3>& points,
                                                const std::vector<BoundaryFacet>& facets,
                                                const SamplingParams& params);

/// One interface ready for queries: samples sorted by grid cell.
struct InterfaceModel {
    InterfaceKey key;
    double support = 0.0;  ///< kernel support h
    bool staircase = false;  ///< its facets are a voxel staircase (is_voxel_staircase)
    PointGrid grid;        ///< cells of side 2h
    std::vector<Vec3> positions;
    std::vector<Eigen::Vector3f> normals;
    /// 1 for the samples within MlsOptions::kCreaseReach supports of a
    /// crease (empty: none is).
    std::vector<std::uint8_t> near_crease;
};

struct ProjectionParams {
    Projection method = Projection::Hpss;  ///< Pss or Hpss
    double reach = 4.0;                    ///< MlsOptions::reach
    /// Not zero: the samples near a crease with normal . facing <
    /// min_facing_cos are left out (MlsModel::project's `facing`).
    Vec3 facing = Vec3::Zero();
    double min_facing_cos = -1.0;
};

/// Iterative projection of p onto the interface's MLS surface; nullopt when
/// no sample lies within reach * h of p or the iteration leaves the samples.
std::optional<MlsPoint> project_onto(const InterfaceModel& model, const Vec3& p,
                                     const ProjectionParams& params);

}  // namespace mavr::detail
