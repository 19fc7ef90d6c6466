// MLS model of the material interfaces (Faraj et al. 2016, section 3.5).
//
// One model per 2-junction (pair of labels): a dense, area-based sampling of
// the input's boundary facets of that pair, with normals consistently
// oriented from the lower label towards the higher one, and a projection
// operator onto the implicit surface it defines:
//   - PSS, Alexa et al. 2001/2003 (plane fit, used for aliased voxel
//     boundaries, where the point positions are smoothed),
//   - Hermite PSS / APSS-like point+normal fit, Alexa & Adamson 2009 (uses
//     the normals; avoids shrinking, used for smooth inputs).
// The model is built once from the original input and kept for the whole
// run, so a later, finer run recovers the input's detail.
#pragma once

#include <mavr/remesh.hpp>
#include <mavr/types.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace mavr {

/// The public choice of remesh.hpp (auto, PSS, Hermite PSS, none).
using Projection = ProjectionMode;

/// A 2-junction: the unordered pair of labels on its two sides, lo < hi.
struct InterfaceKey {
    Label lo = 0, hi = 0;
    auto operator<=>(const InterfaceKey&) const = default;
};

struct BoundaryFacet {
    std::array<std::uint32_t, 3> v;  ///< indices into the point array
    InterfaceKey key;
    /// true when the facet's right-hand normal points from key.lo to key.hi
    bool lo_to_hi = true;
};

struct MlsOptions {
    Projection projection = Projection::Auto;
    /// Sampling density: samples per facet area are chosen so that the mean
    /// sample spacing is about this fraction of the mean facet edge length.
    double sample_spacing = 0.5;
    /// Kernel support h as a multiple of the interface's sample spacing
    /// (sample_spacing * the interface's mean edge length), for HPSS and for
    /// PSS (larger: PSS must smooth the voxel steps away, ~2.3 voxels).
    double hpss_support = 2.5;
    double pss_support = 4.0;
    /// project() returns nullopt when no sample lies within reach * h of p;
    /// between h and reach * h the support grows (doubling) until it holds
    /// samples, so points a few spacings off the surface still project.
    double reach = 4.0;
    /// HPSS only: the facet-interior samples are placed on the Phong
    /// tessellation (Boubekeur & Alexa 2008, shape factor 1/2, which is exact
    /// on quadrics to second order) of the facet with the vertex normals, and
    /// carry the interpolated vertex normal, instead of lying on the flat facet
    /// with its normal; vertices whose normal departs from the facet's by more
    /// than 30 degrees (creases) do not lift. Removes the chordal bias of flat
    /// facets (about edge^2 / 8R inwards on a sphere of radius R).
    bool phong_samples = true;
    /// The feature curves of the input (tagged creases, 1-junctions): the
    /// samples within kCreaseReach supports of one are the only ones
    /// project()'s `facing` may leave out. Elsewhere all samples are fitted:
    /// their blend is what smooths a coarse, untagged polygonal input
    /// (octopus-low 1x: 1.4e-2 from the input with the blend, 1.9-2.7e-2
    /// facing everywhere).
    std::span<const std::array<Vec3, 2>> creases = {};
    /// PSS: the curves held sharp (the user's polylines, a session's
    /// reference creases), whose nearby samples `facing` may leave out as
    /// HPSS's near `creases`. PSS's own `creases` are not: at a voxel
    /// staircase's 1-junction the steps' normals are the axes, and leaving
    /// the steps of one axis out would move the fitted plane by half a voxel.
    /// A direct run needs none (its outer boundary's crease regions are
    /// interfaces of their own, the imaginary sub-labels); a session step
    /// without an imaginary layer has one outer interface, whose PSS fit
    /// otherwise blends two faces of a box at their edge (quadDomainCube:
    /// box edges rounded by up to 0.057, a tenth of a voxel).
    std::span<const std::array<Vec3, 2>> pss_creases = {};
    static constexpr double kCreaseReach = 2.0;
};

/// A point of an MLS surface and the surface's unit normal there, oriented
/// from the interface's lower label towards the higher one.
struct MlsPoint {
    Vec3 position;
    Vec3 normal;
};

class MlsModel {
public:
    /// Builds the models of every interface present in `facets` (a facet's
    /// key may name its labels in either order: lo_to_hi refers to key.lo as
    /// written). Throws Error for bad options or an out-of-range vertex.
    static MlsModel build(const std::vector<Vec3>& points, const std::vector<BoundaryFacet>& facets,
                          const MlsOptions& options = {});
    MlsModel();
    ~MlsModel();
    MlsModel(MlsModel&&) noexcept;
    MlsModel& operator=(MlsModel&&) noexcept;

    /// The projection actually used (Auto resolved: Pss when the boundary is a
    /// voxel staircase, Hpss otherwise).
    Projection projection() const;
    bool has(InterfaceKey key) const;
    /// Projects p onto the MLS surface of the interface; nullopt when the
    /// interface has no sample near p (then callers keep p) or Projection::None.
    /// "Near": within MlsOptions::reach * support(key). The key may name the
    /// labels in either order. Const and free of shared state: safe to call
    /// from several threads at once.
    ///
    /// `facing`, when not zero, is the normal of the remeshed interface at p
    /// (oriented from the lower label to the higher one): then the samples
    /// near a crease (MlsOptions::creases; PSS: pss_creases) whose normal
    /// departs from it by more than kFacingAngleDegrees are left out of the
    /// fit, so that a point beside a crease goes onto its own side's surface
    /// instead of a blend of both sides, which bulges out of a convex crease (the
    /// self-intersecting ring's box ends: at 0.5x 1.3e-2 from the input with
    /// the blend, 4e-3 without projection). Where no sample is left within
    /// reach, all of them are fitted.
    std::optional<Vec3> project(const Vec3& p, InterfaceKey key, const Vec3& facing = Vec3::Zero()) const;
    /// Same, with the MLS surface's normal at the projected point (lo -> hi).
    std::optional<MlsPoint> project_with_normal(const Vec3& p, InterfaceKey key,
                                                const Vec3& facing = Vec3::Zero()) const;
    /// The largest angle between `facing` and the normal of a fitted sample near a crease.
    static constexpr double kFacingAngleDegrees = 40.0;
    /// The kernel support h of the interface (0 when absent): the smoothing
    /// scale of its surface.
    double support(InterfaceKey key) const;
    /// The keys of the interfaces the model samples (lo < hi), sorted; none
    /// with Projection::None.
    std::vector<InterfaceKey> sampled_keys() const;
    /// The point samples of an interface, in no particular order (empty when
    /// it is absent or not sampled): the input's interface as points.
    std::span<const Vec3> samples(InterfaceKey key) const;
    /// Appends to `out` the samples of an interface inside the box [lo, hi]
    /// (a grid query: O(samples in the cells the box overlaps)).
    void samples_in_box(InterfaceKey key, const Vec3& lo, const Vec3& hi, std::vector<Vec3>& out) const;
    /// Whether the interface's input facets are a voxel staircase (judged on
    /// that interface alone, as is_voxel_staircase): its samples are then the
    /// steps, not the surface they stand for.
    bool is_staircase(InterfaceKey key) const;
    /// Number of samples of all interfaces. Memory is about 40 bytes per
    /// sample; a facet gets its vertices plus at most 64 interior samples, and
    /// an interface at most 8 interior samples per facet on average (the
    /// spacing grows when the budget would be exceeded). With the default
    /// spacing a uniform mesh gets about 2 samples per facet (1M facets:
    /// ~2.1M samples, ~80 MB).
    std::size_t num_samples() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// True when most boundary facets are axis-aligned (a voxel staircase): at
/// least 90% of the facet area has normals within 5 degrees of an axis.
bool is_voxel_staircase(const std::vector<Vec3>& points, const std::vector<BoundaryFacet>& facets);

}  // namespace mavr
