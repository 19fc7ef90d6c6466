// Fast shape measures used inside the remesher's loops (the report's exact
// meshcheck-compatible measures are in src/report).
//
// Quality of a tet = the smallest sine of its six dihedral angles
// (Shewchuk, "What is a good linear finite element?", 2002): 0 for flat tets,
// small for slivers, needles and caps alike, sin(70.53 deg) = 0.9428 for the
// regular tet; negative for inverted tets. sin(theta_e) = 3 V |e| / (2 A_i A_j)
// where A_i, A_j are the areas of the two faces meeting at edge e.
#pragma once

#include <mavr/tet_mesh.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <span>

namespace mavr {

inline double min_sin_dihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const double v6 = (b - a).cross(c - a).dot(d - a);  // 6 V
    // squared doubled face areas, face opposite each vertex
    const double A0 = (c - b).cross(d - b).squaredNorm();
    const double A1 = (c - a).cross(d - a).squaredNorm();
    const double A2 = (b - a).cross(d - a).squaredNorm();
    const double A3 = (b - a).cross(c - a).squaredNorm();
    // The dihedral angle at edge ij lies between the faces opposite the two
    // other vertices k, l: sin = 3 V l_ij / (2 area_k area_l) = v6 l_ij /
    // (A_k A_l) with A the doubled areas. The smallest is found on the squares
    // (one square root instead of ten).
    const double s01 = (b - a).squaredNorm() / std::max(A2 * A3, 1e-300);
    const double s02 = (c - a).squaredNorm() / std::max(A1 * A3, 1e-300);
    const double s03 = (d - a).squaredNorm() / std::max(A1 * A2, 1e-300);
    const double s12 = (c - b).squaredNorm() / std::max(A0 * A3, 1e-300);
    const double s13 = (d - b).squaredNorm() / std::max(A0 * A2, 1e-300);
    const double s23 = (d - c).squaredNorm() / std::max(A0 * A1, 1e-300);
    return v6 * std::sqrt(std::min({s01, s02, s03, s12, s13, s23}));
}

inline double min_sin_dihedral(const std::array<Vec3, 4>& p) { return min_sin_dihedral(p[0], p[1], p[2], p[3]); }

/// The worst quality of the material (label > 0) tets among `tets`; 1 when
/// there is none.
inline double worst_material_quality(const TetMesh& mesh, std::span<const TetId> tets) {
    double worst = 1.0;
    for (TetId t : tets)
        if (mesh.label(t) > 0) worst = std::min(worst, min_sin_dihedral(mesh.corners(t)));
    return worst;
}

/// Minimum dihedral angle in degrees (for progress and sliver detection).
inline double min_dihedral_degrees(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const std::array<Vec3, 4> p{a, b, c, d};
    // outward face normals
    std::array<Vec3, 4> n;
    for (int i = 0; i < 4; ++i) {
        const auto& f = kTetFace[i];
        n[i] = (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]).normalized();
    }
    double best = 180.0;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double c0 = std::clamp(-n[i].dot(n[j]), -1.0, 1.0);
            best = std::min(best, std::acos(c0) * 180.0 / 3.14159265358979323846);
        }
    return best;
}

/// Circumcentre of the tet (a, b, c, d), closed form (a + the solution of
/// 2 [b-a; c-a; d-a] x = [|b-a|^2; |c-a|^2; |d-a|^2]); nullopt when the tet is
/// flat.
inline std::optional<Vec3> circumcenter(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const Vec3 u = b - a, v = c - a, w = d - a;
    const double det = 2.0 * u.dot(v.cross(w));
    if (!(std::abs(det) > 0)) return std::nullopt;
    return a + (u.squaredNorm() * v.cross(w) + v.squaredNorm() * w.cross(u) + w.squaredNorm() * u.cross(v)) / det;
}

}  // namespace mavr
