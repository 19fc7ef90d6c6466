// Small hand-made tet configurations shared by the unit tests.
#pragma once

#include <mavr/mesh_data.hpp>
#include <mavr/tet_mesh.hpp>

#include <cmath>
#include <numbers>

namespace mavr::test {

/// One positively oriented tet with the given label.
inline MeshData single_tet(Label label = 1) {
    MeshData m;
    m.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    m.tets = {{0, 1, 2, 3}};
    m.tet_labels = {label};
    return m;
}

/// n tets around the edge (0,0,-1)-(0,0,1), ring vertices on the unit circle.
inline MeshData edge_fan(int n, Label label = 1) {
    MeshData m;
    m.points = {Vec3(0, 0, -1), Vec3(0, 0, 1)};
    for (int k = 0; k < n; ++k) {
        const double a = 2 * std::numbers::pi * k / n;
        m.points.emplace_back(std::cos(a), std::sin(a), 0.0);
    }
    for (int k = 0; k < n; ++k) {
        const std::uint32_t c = 2 + k, d = 2 + (k + 1) % n;
        m.tets.push_back({0, 1, c, d});  // orientation fixed by the mesh build if needed
        m.tet_labels.push_back(label);
    }
    return m;
}

/// The 5-tet decomposition of the unit cube (corner index = x + 2y + 4z);
/// `labels` gives the label of the central tet and of the four corner tets.
inline MeshData five_tet_cube(std::array<Label, 5> labels = {1, 1, 1, 1, 1}) {
    MeshData m;
    for (int k = 0; k < 8; ++k) m.points.emplace_back(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    // central tet on corners 1, 2, 4, 7; corner tets at 0, 3, 5, 6
    m.tets = {{1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}};
    m.tet_labels.assign(labels.begin(), labels.end());
    return m;
}

/// A 2x1x1 box of two 5-tet cubes (mirrored so that they conform), the left
/// cube labeled `left`, the right one `right`.
inline MeshData two_material_box(Label left = 1, Label right = 2) {
    MeshData m;
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x) m.points.emplace_back(x, y, z);
    auto id = [](int x, int y, int z) { return static_cast<std::uint32_t>(x + 3 * (y + 2 * z)); };
    for (int cube = 0; cube < 2; ++cube) {
        const Label l = cube == 0 ? left : right;
        auto c = [&](int k) { return id(cube + (k & 1), (k >> 1) & 1, (k >> 2) & 1); };
        if (cube == 0) {  // central tet on 1, 2, 4, 7
            m.tets.push_back({c(1), c(2), c(4), c(7)});
            m.tets.push_back({c(0), c(1), c(2), c(4)});
            m.tets.push_back({c(3), c(1), c(2), c(7)});
            m.tets.push_back({c(5), c(1), c(4), c(7)});
            m.tets.push_back({c(6), c(2), c(4), c(7)});
        } else {  // mirrored: central tet on 0, 3, 5, 6
            m.tets.push_back({c(0), c(3), c(5), c(6)});
            m.tets.push_back({c(1), c(0), c(3), c(5)});
            m.tets.push_back({c(2), c(0), c(3), c(6)});
            m.tets.push_back({c(4), c(0), c(5), c(6)});
            m.tets.push_back({c(7), c(3), c(5), c(6)});
        }
        for (int k = 0; k < 5; ++k) m.tet_labels.push_back(l);
    }
    return m;
}

/// The live vertex of `m` at p (exactly, up to 1e-12); invalid if none.
inline VertexId vertex_at(const TetMesh& m, const Vec3& p) {
    for (std::size_t v = 0; v < m.vertex_capacity(); ++v)
        if (m.is_alive(VertexId(v)) && !m.is_dummy(VertexId(v)) && (m.position(VertexId(v)) - p).norm() < 1e-12)
            return VertexId(v);
    return VertexId{};
}

}  // namespace mavr::test
