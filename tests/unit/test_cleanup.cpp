// Unit tests of the opt-in clean-up (issue 6): small-component merge on tet
// meshes and voxel images, the diagonal-contact rule, "no option, no change",
// and the errors.
#include <mavr/cleanup.hpp>
#include <mavr/image.hpp>
#include <mavr/io.hpp>
#include <mavr/quality.hpp>
#include <mavr/remesh.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

namespace fs = std::filesystem;
using namespace mavr;

namespace {

const fs::path kShared = MAVR_SHARED_DIR;

LabelImage image_of(std::array<std::int64_t, 3> dims, std::vector<Label> values) {
    LabelImage image;
    image.dims = dims;
    image.values = std::move(values);
    return image;
}

/// A 3x3x3 block of label 1 (naive mesh, no background) whose centre voxel's
/// central tet has label 2: a single-tet island inside another material.
MeshData single_tet_island() {
    MeshData mesh = naive_mesh(image_of({3, 3, 3}, std::vector<Label>(27, 1)), {.crop = false});
    std::size_t best = 0;
    double nearest = std::numeric_limits<double>::max();
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
        Vec3 c = Vec3::Zero();
        for (auto v : mesh.tets[t]) c += mesh.points[v] / 4.0;
        if (const double d = (c - Vec3(1, 1, 1)).norm(); d < nearest) nearest = d, best = t;
    }
    mesh.tet_labels[best] = 2;
    return mesh;
}

std::size_t count_label(const MeshData& mesh, Label l) {
    return static_cast<std::size_t>(std::count(mesh.tet_labels.begin(), mesh.tet_labels.end(), l));
}

}  // namespace

// ---- tet meshes ----------------------------------------------------------------

TEST(CleanupMesh, SingleTetIslandIsMergedIntoTheSurroundingMaterial) {
    MeshData mesh = single_tet_island();
    const std::size_t tets = mesh.tets.size();
    ASSERT_EQ(count_label(mesh, 2), 1u);
    const CleanupReport r = remove_small_components(mesh, {.min_component_volume = 0.5});
    ASSERT_EQ(r.merged.size(), 1u);
    EXPECT_EQ(r.merged[0].from, 2);
    EXPECT_EQ(r.merged[0].to, 1);
    EXPECT_EQ(r.merged[0].elements, 1u);
    EXPECT_NEAR(r.merged[0].volume, 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(r.merged[0].interface_area, r.merged[0].boundary_area, 1e-12);  // all of it against label 1
    EXPECT_EQ(count_label(mesh, 2), 0u);
    EXPECT_EQ(mesh.tets.size(), tets);  // relabelled, nothing deleted
    EXPECT_EQ(r.removed_tets, 0u);
    EXPECT_TRUE(r.signature_before.labels.contains(2));
    EXPECT_FALSE(r.signature_after.labels.contains(2));
    EXPECT_EQ(r.signature_after, topology_signature(mesh));
    EXPECT_NEAR(r.volume_after.at(1), 27.0, 1e-9);
    const auto json = to_json(r);
    EXPECT_EQ(json["components_merged"], 1);
    EXPECT_EQ(json["merged"][0]["from"], 2);
    EXPECT_FALSE(json["signature_changes"].empty());
}

TEST(CleanupMesh, IslandOfExactlyTheBoundIsKept) {
    MeshData mesh = single_tet_island();
    const double volume = material_volumes(mesh).at(2);
    MeshData kept = mesh;
    const CleanupReport r = remove_small_components(kept, {.min_component_volume = volume});
    EXPECT_TRUE(r.merged.empty());
    EXPECT_EQ(count_label(kept, 2), 1u);
    EXPECT_EQ(r.signature_before, r.signature_after);
    const CleanupReport above =
        remove_small_components(mesh, {.min_component_volume = std::nextafter(volume, 1e300)});
    EXPECT_EQ(above.merged.size(), 1u);
}

TEST(CleanupMesh, WithoutABoundNothingChanges) {
    MeshData mesh = single_tet_island();
    const MeshData original = mesh;
    const CleanupReport r = remove_small_components(mesh, {});
    EXPECT_FALSE(r.changed());
    EXPECT_EQ(mesh.points, original.points);
    EXPECT_EQ(mesh.tets, original.tets);
    EXPECT_EQ(mesh.tet_labels, original.tet_labels);
    EXPECT_EQ(r.signature_before, r.signature_after);
    EXPECT_EQ(r.signature_after, topology_signature(original));
}

TEST(CleanupMesh, NegativeOrNanBoundsAreErrorsNamingTheValue) {
    MeshData mesh = single_tet_island();
    try {
        remove_small_components(mesh, {.min_component_volume = -1.5});
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("-1.5"), std::string::npos) << e.what();
    }
    EXPECT_THROW(remove_small_components(mesh, {.min_component_volume = std::nan("")}), Error);
    LabelImage image = image_of({2, 2, 2}, std::vector<Label>(8, 1));
    EXPECT_THROW(clean_label_image(image, {.min_component_volume = -2}), Error);
}

TEST(CleanupMesh, IslandOnTheOutsideOfAMeshWithoutBackgroundIsDeleted) {
    // One voxel of label 2 at a corner of a 3x3x3 block: its boundary is half
    // outside (3 faces) and half label 1 (3 faces); ties go to the smaller
    // label, the outside (0). Without background tets it is deleted.
    std::vector<Label> v(27, 1);
    v[0] = 2;
    MeshData mesh = naive_mesh(image_of({3, 3, 3}, v), {.crop = false});
    const std::size_t tets = mesh.tets.size(), points = mesh.points.size();
    const CleanupReport r = remove_small_components(mesh, {.min_component_volume = 1.5});
    ASSERT_EQ(r.merged.size(), 1u);
    EXPECT_EQ(r.merged[0].to, kBackground);
    EXPECT_EQ(r.removed_tets, 5u);
    EXPECT_EQ(mesh.tets.size(), tets - 5);
    EXPECT_EQ(mesh.points.size(), points - 1);  // the corner of the box is used by nothing else
    EXPECT_NO_THROW(check_consistency(mesh, "cleaned"));
    EXPECT_EQ(count_label(mesh, kBackground), 0u);
}

TEST(CleanupMesh, RealInputInvariants) {
    const fs::path in = kShared / "data/meshes/ircad_tets_labled.mesh";
    if (!fs::exists(in)) GTEST_SKIP() << "no shared data";
    MeshData mesh = read_mesh(in);
    const double l0 = mean_boundary_edge_length(mesh);
    const double bound = l0 * l0 * l0;
    const CleanupReport r = remove_small_components(mesh, {.min_component_volume = bound});
    EXPECT_FALSE(r.merged.empty());
    // every change is a component below the bound, merged into another label
    std::map<Label, double> out, in_volume;
    for (const auto& c : r.merged) {
        EXPECT_LT(c.volume, bound);
        EXPECT_NE(c.from, c.to);
        EXPECT_GT(c.interface_area, 0);
        EXPECT_LE(c.interface_area, c.boundary_area * (1 + 1e-12));
        out[c.from] += c.volume;
        in_volume[c.to] += c.volume;
    }
    // nothing else moves: per material, the volume changes by what was merged in or out
    for (const auto& [label, before] : r.volume_before) {
        const double after = r.volume_after.contains(label) ? r.volume_after.at(label) : 0.0;
        EXPECT_NEAR(after - before, in_volume[label] - out[label], 1e-9 * (1 + before)) << "label " << label;
    }
    // no material has more components than before; the result is stable
    for (const auto& [label, cell] : r.signature_after.labels)
        EXPECT_LE(cell.components, r.signature_before.labels.at(label).components) << label;
    MeshData again = mesh;
    EXPECT_TRUE(remove_small_components(again, {.min_component_volume = bound}).merged.empty());
    // deterministic
    MeshData twice = read_mesh(in);
    const CleanupReport r2 = remove_small_components(twice, {.min_component_volume = bound});
    EXPECT_EQ(twice.tet_labels, mesh.tet_labels);
    EXPECT_EQ(r2.merged.size(), r.merged.size());
}

// ---- images ----------------------------------------------------------------------

TEST(CleanupImage, SingleVoxelIslandMergedByMostSharedFaces) {
    // 3x3x3 of label 1, centre voxel 2; one face neighbour of it is 3: the
    // island shares 5 faces with 1 and 1 with 3.
    std::vector<Label> v(27, 1);
    v[13] = 2;
    v[14] = 3;
    LabelImage image = image_of({3, 3, 3}, v);
    const CleanupReport r = clean_label_image(image, {.min_component_volume = 1.5});
    // label 3 (one voxel, 1 face with 2 then 5 with 1) is also below 1.5; smallest first, ties by label: 2 first
    ASSERT_EQ(r.merged.size(), 2u);
    EXPECT_EQ(r.merged[0].from, 2);
    EXPECT_EQ(r.merged[0].to, 1);
    EXPECT_EQ(r.merged[0].first_voxel, (std::array<std::int64_t, 3>{1, 1, 1}));
    EXPECT_DOUBLE_EQ(r.merged[0].interface_area, 5.0);
    EXPECT_EQ(r.merged[1].from, 3);
    EXPECT_EQ(image.values, std::vector<Label>(27, 1));
}

TEST(CleanupImage, SharedAreaIsPhysicalWithAnisotropicVoxels) {
    // 3x3x1: columns x = 0 and x = 2 of label 1, (1,0) and (1,2) of label 3,
    // the centre an island of label 2: two faces with 1 (normal x), two with 3 (normal y).
    const std::vector<Label> values{1, 3, 1, 1, 2, 1, 1, 3, 1};
    for (const auto& [spacing, expected] : {std::pair{Vec3(1, 2, 1), Label{1}}, std::pair{Vec3(2, 1, 1), Label{3}}}) {
        LabelImage image = image_of({3, 3, 1}, values);
        image.spacing = spacing;
        const CleanupReport r = clean_label_image(image, {.min_component_volume = 2.5});
        ASSERT_FALSE(r.merged.empty());
        EXPECT_EQ(r.merged[0].from, 2);
        EXPECT_EQ(r.merged[0].to, expected) << "spacing " << spacing.transpose();
        EXPECT_DOUBLE_EQ(r.merged[0].interface_area, 4.0);
        EXPECT_DOUBLE_EQ(r.merged[0].boundary_area, 6.0);
        EXPECT_EQ(image.values[4], expected);
    }
}

TEST(CleanupImage, EdgeContactIn2x2x2IsConnected) {
    // z = 0: label 1 at (0,0) and (1,1), label 2 at (1,0) and (0,1); z = 1: all 2.
    // Both labels have an edge contact on the z edge of layer 0; label 1 (fewer
    // voxels) is connected through the bridge with more face neighbours of
    // label 1 (a tie), the lower index: voxel (1,0,0).
    LabelImage image = image_of({2, 2, 2}, {1, 2, 2, 1, 2, 2, 2, 2});
    const MeshData before = naive_mesh(image, {.crop = false});
    EXPECT_EQ(topology_signature(before).labels.at(1).components, 2);
    EXPECT_GE(count_diagonal_contacts(image), 1u);
    const CleanupReport r = clean_label_image(image, {.fix_diagonal_contacts = true});
    EXPECT_EQ(image.values, (std::vector<Label>{1, 1, 2, 1, 2, 2, 2, 2}));
    ASSERT_EQ(r.relabelled_voxels.size(), 1u);
    EXPECT_EQ(r.relabelled_voxels[0].voxel, (std::array<std::int64_t, 3>{1, 0, 0}));
    EXPECT_EQ(r.relabelled_voxels[0].kind, "edge");
    EXPECT_EQ(r.diagonal_contacts_remaining, 0u);
    EXPECT_EQ(count_diagonal_contacts(image), 0u);
    const TopologySignature after = topology_signature(naive_mesh(image, {.crop = false}));
    EXPECT_EQ(after.labels.at(1).components, 1);
    EXPECT_EQ(after.labels.at(2).components, 1);
}

TEST(CleanupImage, VertexContactIsConnectedByTwoVoxels) {
    LabelImage image = image_of({2, 2, 2}, {1, 2, 2, 2, 2, 2, 2, 1});
    EXPECT_EQ(count_diagonal_contacts(image), 1u);
    const CleanupReport r = clean_label_image(image, {.fix_diagonal_contacts = true});
    ASSERT_EQ(r.relabelled_voxels.size(), 2u);
    EXPECT_EQ(r.relabelled_voxels[0].kind, "vertex");
    // the first path, x then y: (1,0,0), (1,1,0)
    EXPECT_EQ(image.values, (std::vector<Label>{1, 1, 2, 1, 2, 2, 2, 1}));
    EXPECT_EQ(count_diagonal_contacts(image), 0u);
    const TopologySignature after = topology_signature(naive_mesh(image, {.crop = false}));
    EXPECT_EQ(after.labels.at(1).components, 1);
    EXPECT_EQ(after.labels.at(2).components, 1);
}

TEST(CleanupImage, BackgroundContactIsSeparatedWithoutThinningAMaterial) {
    // z = 0: background at (0,0) and (1,1), labels 2 and 3 at (1,0) and (0,1); z = 1: label 2 and 3 halves.
    LabelImage image = image_of({2, 2, 2}, {0, 2, 3, 0, 2, 2, 3, 3});
    const std::vector<Label> original = image.values;
    ASSERT_GE(count_diagonal_contacts(image), 1u);
    const CleanupReport r = clean_label_image(image, {.fix_diagonal_contacts = true});
    EXPECT_EQ(count_diagonal_contacts(image), 0u);
    ASSERT_FALSE(r.relabelled_voxels.empty());
    for (std::size_t c = 0; c < 8; ++c)
        if (original[c] > 0) EXPECT_EQ(image.values[c], original[c]) << "material voxel " << c << " changed";
    for (const auto& v : r.relabelled_voxels) EXPECT_EQ(v.from, kBackground);
}

TEST(CleanupImage, WithoutOptionsTheImageIsUntouched) {
    const fs::path in = kShared / "data/images/mickey.inr.gz";
    if (!fs::exists(in)) GTEST_SKIP() << "no shared data";
    LabelImage image = read_label_image(in);
    const std::vector<Label> original = image.values;
    const CleanupReport r = clean_label_image(image, {});
    EXPECT_FALSE(r.changed());
    EXPECT_EQ(image.values, original);
}

TEST(CleanupImage, SharedImagesEndWithoutContactsAndWithoutSmallIslands) {
    for (const char* name : {"quadDomainCube.inr", "cleaver_spheres_argmax.inr.gz", "mickey.inr.gz"}) {
        const fs::path in = kShared / "data/images" / name;
        if (!fs::exists(in)) GTEST_SKIP() << "no shared data";
        LabelImage image = map_image_labels(read_label_image(in), {});
        const double voxel = image.spacing.prod();
        const CleanupReport r = clean_label_image(image, {.min_component_volume = 8 * voxel, .fix_diagonal_contacts = true});
        EXPECT_EQ(r.diagonal_contacts_remaining, 0u) << name;
        EXPECT_EQ(count_diagonal_contacts(image), 0u) << name;
        // a second pass finds nothing to do
        LabelImage again = image;
        EXPECT_FALSE(clean_label_image(again, {.min_component_volume = 8 * voxel, .fix_diagonal_contacts = true})
                         .changed())
            << name;
        const MeshData mesh = naive_mesh(image);
        EXPECT_EQ(topology_signature(mesh).nonmanifold_faces, 0) << name;
    }
}

TEST(CleanupImage, MapImageLabelsMatchesTheNaiveMesh) {
    LabelImage image = image_of({3, 1, 1}, {5, 7, 9});
    const NaiveMeshOptions options{.background = 5, .crop = false, .relabel = {{7, 8}}, .drop = {9}};
    const LabelImage mapped = map_image_labels(image, options);
    EXPECT_EQ(mapped.values, (std::vector<Label>{0, 8, 0}));
    EXPECT_EQ(naive_mesh(image, options).tet_labels, naive_mesh(mapped, {.crop = false}).tet_labels);
}
