// Basic vocabulary shared by every part of mavr: coordinates, labels, errors.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace mavr {

using Vec3 = Eigen::Vector3d;

/// Material label of a tetrahedron. 0 is the background (the paper's imaginary
/// tets), negative values mark the dummy tets that close the complex.
using Label = std::int32_t;
inline constexpr Label kBackground = 0;
inline constexpr Label kDummyLabel = -1;

// Imaginary sub-labels (issue 5, Faraj et al. 2016 section 4.8): to preserve
// the creases of the outer boundary, the imaginary (background) tets are
// segmented into regions, region k >= 1 getting label -1 - k (-2, -3, ...),
// so that region borders become 1-junctions "material + two imaginary labels".
// They exist only inside the remesher: 0 and every label < kDummyLabel are
// imaginary, kDummyLabel alone is dummy, labels > 0 are materials; outputs
// write imaginary tets (when kept) with label 0.
inline constexpr bool is_material_label(Label l) { return l > 0; }
inline constexpr bool is_dummy_label(Label l) { return l == kDummyLabel; }
inline constexpr bool is_imaginary_label(Label l) { return l == kBackground || l < kDummyLabel; }
/// The label of imaginary region k (k >= 1).
inline constexpr Label imaginary_region_label(int k) { return kDummyLabel - k; }

/// Every user-facing failure (bad file, bad option, impossible request) is
/// reported as an Error whose message names the file, line or value.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace mavr
