// Where the input's features force small angles (Faraj et al. 2016, section
// 6): after sliver removal, the material tets still under the minimum angle,
// grouped into places (tets sharing vertices), each with what holds it: a tet
// whose every vertex lies on an interface, a 1-junction or a corner has the
// shape the kept feature complex gives it, and one smaller than its target
// sits where input features are closer than the target.
#pragma once

#include "ops/context.hpp"

#include <mavr/remesh.hpp>

#include <string>

namespace mavr {

/// The material tets of ctx.mesh under `min_angle` degrees, and their places.
LowQualitySummary find_low_quality(const ops::OpContext& ctx, double min_angle);

/// One line for the progress output ("quality: ...").
std::string describe(const LowQualitySummary& summary);

}  // namespace mavr
