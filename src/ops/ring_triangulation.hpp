// The best triangulation of an edge's ring polygon (Klincsek 1980, as used
// for edge removal by Shewchuk 2002): over all triangulations of the polygon
// 0, 1, ..., n-1, the one whose worst triangle score is largest, by dynamic
// programming in O(n^3). Shared by the volume edge removal (ops/flip.cpp) and
// the boundary edge flip (ops/boundary_flip.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <vector>

namespace mavr::ops {

/// Largest ring an edge removal considers.
inline constexpr int kMaxEdgeRemovalRing = 10;

struct RingTriangulation {
    double quality = -2.0;                     ///< worst triangle score (-2: none, n < 3)
    std::vector<std::array<int, 3>> triangles;  ///< (i, k, j) with i < k < j
};

/// `score(i, k, j)` rates triangle (i, k, j), i < k < j; n <= kMaxEdgeRemovalRing.
template <class Score>
RingTriangulation best_ring_triangulation(int n, Score&& score) {
    RingTriangulation result;
    if (n < 3 || n > kMaxEdgeRemovalRing) return result;
    double best[kMaxEdgeRemovalRing][kMaxEdgeRemovalRing];
    int choice[kMaxEdgeRemovalRing][kMaxEdgeRemovalRing];
    for (int i = 0; i + 1 < n; ++i) best[i][i + 1] = 2.0;  // an edge: nothing to triangulate
    for (int len = 2; len < n; ++len)
        for (int i = 0; i + len < n; ++i) {
            const int j = i + len;
            best[i][j] = -2.0;
            choice[i][j] = -1;
            for (int k = i + 1; k < j; ++k) {
                const double q = std::min({best[i][k], best[k][j], score(i, k, j)});
                if (q > best[i][j]) {
                    best[i][j] = q;
                    choice[i][j] = k;
                }
            }
        }
    result.quality = best[0][n - 1];
    if (choice[0][n - 1] < 0) return result;
    std::vector<std::array<int, 2>> stack{{0, n - 1}};
    while (!stack.empty()) {
        const auto [i, j] = stack.back();
        stack.pop_back();
        if (j - i < 2) continue;
        const int k = choice[i][j];
        result.triangles.push_back({i, k, j});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return result;
}

}  // namespace mavr::ops
