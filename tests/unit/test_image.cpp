// Tests of the label image readers (INRIA, NIfTI-1, NRRD, MetaImage) and of
// the naive 5-tets-per-voxel mesh. Small fixtures are written by the tests
// into a temporary folder; the shared images come from MAVR_SHARED_DIR.
#include <mavr/image.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;
using mavr::LabelImage;
using mavr::MeshData;
using mavr::NaiveMeshOptions;
using mavr::Vec3;
using Bytes = std::vector<std::uint8_t>;

namespace {

// ============================================================ fixture helpers

class TempDir {
public:
    TempDir() {
        static int counter = 0;
        path_ = fs::temp_directory_path() / fmt::format("mavr_test_image_{}_{}", ::getpid(), counter++);
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    fs::path operator/(const std::string& name) const { return path_ / name; }

private:
    fs::path path_;
};

void write_file(const fs::path& path, const Bytes& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(out.good()) << path;
}

Bytes to_bytes(std::string_view s) { return Bytes(s.begin(), s.end()); }

Bytes concat(Bytes a, const Bytes& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

/// gzip (window bits 31) or zlib (15) compression.
Bytes deflate_bytes(const Bytes& in, bool gzip) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY), Z_OK);
    Bytes out(deflateBound(&z, static_cast<uLong>(in.size())) + 64);
    z.next_in = const_cast<Bytef*>(in.data());
    z.avail_in = static_cast<uInt>(in.size());
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

template <class T>
void put(Bytes& bytes, std::size_t at, T value, bool big_endian) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    if (bytes.size() < at + sizeof(T)) bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, b, sizeof(T));
}

template <class T>
Bytes samples(const std::vector<double>& values, bool big_endian) {
    Bytes bytes;
    for (std::size_t n = 0; n < values.size(); ++n) put<T>(bytes, n * sizeof(T), static_cast<T>(values[n]), big_endian);
    return bytes;
}

using Dims = std::array<std::int64_t, 3>;

/// A small test volume: distinct-ish values, with an offset to exercise the
/// high byte of wide types.
std::vector<double> test_values(const Dims& d, double offset = 0) {
    std::vector<double> v;
    for (std::int64_t k = 0; k < d[2]; ++k)
        for (std::int64_t j = 0; j < d[1]; ++j)
            for (std::int64_t i = 0; i < d[0]; ++i) v.push_back(offset + static_cast<double>((i + 2 * j + 3 * k) % 7));
    return v;
}

void expect_values(const LabelImage& image, const Dims& dims, const std::vector<double>& values) {
    ASSERT_EQ(image.dims, dims);
    ASSERT_EQ(image.values.size(), values.size());
    for (std::size_t n = 0; n < values.size(); ++n)
        ASSERT_EQ(image.values[n], static_cast<mavr::Label>(values[n])) << "voxel " << n;
}

void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-9) {
    EXPECT_NEAR(a[0], b[0], tol);
    EXPECT_NEAR(a[1], b[1], tol);
    EXPECT_NEAR(a[2], b[2], tol);
}

/// Expects read_label_image to throw mavr::Error whose message names the file
/// and contains `part`.
void expect_read_error(const fs::path& path, const std::string& part) {
    try {
        (void)mavr::read_label_image(path);
        ADD_FAILURE() << path << ": expected an Error containing '" << part << "'";
    } catch (const mavr::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path.filename().string()), std::string::npos) << msg;
        EXPECT_NE(msg.find(part), std::string::npos) << "expected '" << part << "' in: " << msg;
    }
}

// ---------------------------------------------------------------- INR

Bytes make_inr(const Dims& d, const std::string& type, int bits, const std::string& cpu, const Bytes& data,
               const std::string& extra = "") {
    std::string h = fmt::format("#INRIMAGE-4#{{\nXDIM={}\nYDIM={}\nZDIM={}\nVDIM=1\nTYPE={}\nPIXSIZE={} bits\nCPU={}\n{}",
                                d[0], d[1], d[2], type, bits, cpu, extra);
    const std::size_t total = (h.size() + 4 + 255) / 256 * 256;
    h.append(total - 4 - h.size(), '\n');
    h += "##}\n";
    return concat(to_bytes(h), data);
}

// ---------------------------------------------------------------- NIfTI-1

struct NiftiSpec {
    Dims dims{3, 4, 5};
    std::int16_t datatype = 2;
    std::int16_t bitpix = 8;
    bool big_endian = false;
    std::array<float, 4> pixdim{1, 1, 1, 1};  // qfac, dx, dy, dz
    float slope = 0, inter = 0;
    std::int16_t qform_code = 0, sform_code = 0;
    std::array<float, 6> quatern{};  // b, c, d, qoffset x, y, z
    std::array<float, 12> srow{};
    float vox_offset = 352;
    std::string magic = std::string("n+1\0", 4);
    std::int32_t sizeof_hdr = 348;
};

Bytes nifti_header(const NiftiSpec& s) {
    Bytes h(348, 0);
    const bool be = s.big_endian;
    put<std::int32_t>(h, 0, s.sizeof_hdr, be);
    put<std::int16_t>(h, 40, 3, be);
    for (int a = 0; a < 3; ++a) put<std::int16_t>(h, 42 + 2 * a, static_cast<std::int16_t>(s.dims[a]), be);
    for (int a = 3; a < 7; ++a) put<std::int16_t>(h, 42 + 2 * a, 1, be);
    put<std::int16_t>(h, 70, s.datatype, be);
    put<std::int16_t>(h, 72, s.bitpix, be);
    for (int a = 0; a < 4; ++a) put<float>(h, 76 + 4 * a, s.pixdim[a], be);
    put<float>(h, 108, s.vox_offset, be);
    put<float>(h, 112, s.slope, be);
    put<float>(h, 116, s.inter, be);
    put<std::int16_t>(h, 252, s.qform_code, be);
    put<std::int16_t>(h, 254, s.sform_code, be);
    for (int q = 0; q < 6; ++q) put<float>(h, 256 + 4 * q, s.quatern[q], be);
    for (int r = 0; r < 12; ++r) put<float>(h, 280 + 4 * r, s.srow[r], be);
    std::memcpy(h.data() + 344, s.magic.data(), 4);
    return h;
}

Bytes make_nii(const NiftiSpec& s, const Bytes& data) {
    Bytes h = nifti_header(s);
    h.resize(static_cast<std::size_t>(s.vox_offset), 0);  // the 4 extension bytes (zero: none)
    return concat(h, data);
}

// ---------------------------------------------------------------- NRRD / MetaImage

Bytes make_nrrd(const Dims& d, const std::string& type, const std::string& encoding, const std::string& extra,
                const Bytes& data) {
    const std::string h = fmt::format("NRRD0004\n# a comment\ntype: {}\ndimension: 3\nsizes: {} {} {}\nencoding: {}\n{}"
                                      "key:=value\n\n",
                                      type, d[0], d[1], d[2], encoding, extra);
    return concat(to_bytes(h), data);
}

Bytes make_mha(const Dims& d, const std::string& type, const std::string& extra, const Bytes& data,
               const std::string& data_file = "LOCAL") {
    const std::string h = fmt::format("ObjectType = Image\nNDims = 3\nDimSize = {} {} {}\n{}ElementType = {}\n"
                                      "ElementDataFile = {}\n",
                                      d[0], d[1], d[2], extra, type, data_file);
    return concat(to_bytes(h), data);
}

// ============================================================ naive mesh checks

double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return (b - a).cross(c - a).dot(d - a) / 6.0;
}

struct Box {
    Dims lo{}, hi{};
    std::int64_t size(int a) const { return hi[a] - lo[a]; }
    std::int64_t voxels() const { return size(0) * size(1) * size(2); }
};

/// The tet label of each voxel value, computed independently of the mesher.
mavr::Label expected_label(mavr::Label v, const NaiveMeshOptions& o) {
    if (auto it = o.relabel.find(v); it != o.relabel.end()) v = it->second;
    if (v == o.background) return 0;
    for (auto d : o.drop)
        if (d == v) return 0;
    return v;
}

Box expected_box(const LabelImage& image, const NaiveMeshOptions& o) {
    Box all{{0, 0, 0}, image.dims};
    if (!o.crop) return all;
    Box b{{image.dims[0], image.dims[1], image.dims[2]}, {-1, -1, -1}};
    for (std::int64_t k = 0; k < image.dims[2]; ++k)
        for (std::int64_t j = 0; j < image.dims[1]; ++j)
            for (std::int64_t i = 0; i < image.dims[0]; ++i)
                if (expected_label(image.at(i, j, k), o) != 0) {
                    const Dims ijk{i, j, k};
                    for (int a = 0; a < 3; ++a) {
                        b.lo[a] = std::min(b.lo[a], ijk[a]);
                        b.hi[a] = std::max(b.hi[a], ijk[a] + 1);
                    }
                }
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = std::max<std::int64_t>(0, b.lo[a] - o.margin);
        b.hi[a] = std::min<std::int64_t>(image.dims[a], b.hi[a] + o.margin);
    }
    return b;
}

struct UnionFind {
    std::vector<std::uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

/// Number of 6-connected voxel components of each label within the box.
std::map<mavr::Label, int> voxel_components(const LabelImage& image, const Box& box, const NaiveMeshOptions& o) {
    const auto nx = box.size(0), ny = box.size(1), nz = box.size(2);
    std::vector<mavr::Label> label(static_cast<std::size_t>(box.voxels()));
    for (std::int64_t k = 0; k < nz; ++k)
        for (std::int64_t j = 0; j < ny; ++j)
            for (std::int64_t i = 0; i < nx; ++i)
                label[static_cast<std::size_t>(i + nx * (j + ny * k))] =
                    expected_label(image.at(box.lo[0] + i, box.lo[1] + j, box.lo[2] + k), o);
    std::vector<char> seen(label.size(), 0);
    std::map<mavr::Label, int> count;
    std::vector<std::int64_t> stack;
    for (std::size_t start = 0; start < label.size(); ++start) {
        if (seen[start]) continue;
        ++count[label[start]];
        seen[start] = 1;
        stack.assign(1, static_cast<std::int64_t>(start));
        while (!stack.empty()) {
            const auto v = stack.back();
            stack.pop_back();
            const std::int64_t i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
            const std::int64_t nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                           {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
            for (const auto& n : nb) {
                if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= nx || n[1] >= ny || n[2] >= nz) continue;
                const auto w = static_cast<std::size_t>(n[0] + nx * (n[1] + ny * n[2]));
                if (seen[w] || label[w] != label[start]) continue;
                seen[w] = 1;
                stack.push_back(static_cast<std::int64_t>(w));
            }
        }
    }
    return count;
}

/// Index-space coordinates of every point (the voxel corner (i,j,k) sits at
/// to_physical(i - 0.5, j - 0.5, k - 0.5)); fails if a point is off the grid.
std::vector<std::array<std::int64_t, 3>> grid_coordinates(const LabelImage& image, const MeshData& mesh) {
    const Eigen::Matrix3d a = image.direction * image.spacing.asDiagonal();
    const Eigen::Matrix3d inv = a.inverse();
    std::vector<std::array<std::int64_t, 3>> grid(mesh.points.size());
    for (std::size_t p = 0; p < mesh.points.size(); ++p) {
        const Vec3 ijk = inv * (mesh.points[p] - image.origin) + Vec3::Constant(0.5);
        for (int c = 0; c < 3; ++c) {
            grid[p][c] = std::llround(ijk[c]);
            if (std::abs(ijk[c] - static_cast<double>(grid[p][c])) > 1e-6) {
                ADD_FAILURE() << "point " << p << " is not a voxel corner";
                return {};
            }
        }
    }
    return grid;
}

/// Checks the naive mesh of `image` against everything the 5-tet grid must
/// satisfy. With `topology`, also conformity and component counts (cost:
/// sorting 4 faces per tet).
void check_naive_mesh(const LabelImage& image, const NaiveMeshOptions& o, const MeshData& mesh, bool topology = true) {
    const Box box = expected_box(image, o);
    const auto np = static_cast<std::size_t>((box.size(0) + 1) * (box.size(1) + 1) * (box.size(2) + 1));
    ASSERT_EQ(mesh.points.size(), np);
    ASSERT_EQ(mesh.tets.size(), static_cast<std::size_t>(5 * box.voxels()));
    ASSERT_EQ(mesh.tet_labels.size(), mesh.tets.size());
    EXPECT_NO_THROW(mavr::check_consistency(mesh, "naive mesh"));

    // Points: exactly the corners of the box, each once.
    const auto grid = grid_coordinates(image, mesh);
    ASSERT_EQ(grid.size(), mesh.points.size());
    {
        std::vector<char> hit(np, 0);
        for (const auto& g : grid) {
            for (int c = 0; c < 3; ++c) ASSERT_TRUE(g[c] >= box.lo[c] && g[c] <= box.hi[c]);
            const auto id = static_cast<std::size_t>((g[0] - box.lo[0]) +
                                                     (box.size(0) + 1) * ((g[1] - box.lo[1]) + (box.size(1) + 1) * (g[2] - box.lo[2])));
            ASSERT_FALSE(hit[id]) << "two points at one corner";
            hit[id] = 1;
        }
    }

    // Orientation and volume.
    const double voxel_volume = image.spacing.prod() * std::abs(image.direction.determinant());
    double total = 0;
    std::vector<char> used(np, 0);
    for (const auto& t : mesh.tets) {
        const double v = signed_volume(mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
        ASSERT_GT(v, 1e-3 * voxel_volume) << "tet not positively oriented";
        total += v;
        for (auto p : t) used[p] = 1;
    }
    EXPECT_NEAR(total, voxel_volume * static_cast<double>(box.voxels()), 1e-6 * total);
    EXPECT_TRUE(std::all_of(used.begin(), used.end(), [](char u) { return u; })) << "unused point";

    // Tets per label = 5 x voxels per label.
    std::map<mavr::Label, std::int64_t> tets_per_label, voxels_per_label;
    for (auto l : mesh.tet_labels) ++tets_per_label[l];
    for (std::int64_t k = box.lo[2]; k < box.hi[2]; ++k)
        for (std::int64_t j = box.lo[1]; j < box.hi[1]; ++j)
            for (std::int64_t i = box.lo[0]; i < box.hi[0]; ++i) voxels_per_label[expected_label(image.at(i, j, k), o)] += 5;
    EXPECT_EQ(tets_per_label, voxels_per_label);
    if (!topology) return;

    // Conformity: each face is shared by two tets, or lies on the box hull.
    const std::uint64_t n = np;
    ASSERT_LT(n, std::uint64_t{1} << 21) << "face key packing needs fewer points";
    std::vector<std::pair<std::uint64_t, std::uint32_t>> faces;
    faces.reserve(4 * mesh.tets.size());
    for (std::uint32_t t = 0; t < mesh.tets.size(); ++t)
        for (int skip = 0; skip < 4; ++skip) {
            std::array<std::uint64_t, 3> f{};
            for (int v = 0, m = 0; v < 4; ++v)
                if (v != skip) f[m++] = mesh.tets[t][v];
            std::sort(f.begin(), f.end());
            faces.emplace_back((f[0] * n + f[1]) * n + f[2], t);
        }
    std::sort(faces.begin(), faces.end());
    auto on_hull = [&](std::uint64_t key) {
        const std::uint64_t ids[3] = {key / (n * n), (key / n) % n, key % n};
        for (int a = 0; a < 3; ++a)
            for (auto side : {box.lo[a], box.hi[a]})
                if (std::all_of(ids, ids + 3, [&](std::uint64_t p) { return grid[p][a] == side; })) return true;
        return false;
    };
    UnionFind components(mesh.tets.size());
    std::size_t hull_faces = 0;
    for (std::size_t f = 0; f < faces.size();) {
        std::size_t g = f;
        while (g < faces.size() && faces[g].first == faces[f].first) ++g;
        const std::size_t count = g - f;
        ASSERT_LE(count, 2u) << "a face shared by more than two tets";
        if (count == 1) {
            ASSERT_TRUE(on_hull(faces[f].first)) << "an unshared face inside the box: the mesh does not conform";
            ++hull_faces;
        } else {
            const auto a = faces[f].second, b = faces[f + 1].second;
            if (mesh.tet_labels[a] == mesh.tet_labels[b]) components.unite(a, b);
        }
        f = g;
    }
    const auto nx = box.size(0), ny = box.size(1), nz = box.size(2);
    EXPECT_EQ(hull_faces, static_cast<std::size_t>(4 * (nx * ny + ny * nz + nx * nz)));

    // Face-connected tet components per label = 6-connected voxel components.
    std::map<mavr::Label, int> tet_components;
    for (std::uint32_t t = 0; t < mesh.tets.size(); ++t)
        if (components.find(t) == t) ++tet_components[mesh.tet_labels[t]];
    EXPECT_EQ(tet_components, voxel_components(image, box, o));
}

// ============================================================ shared data

fs::path shared_image(const std::string& name) { return fs::path(MAVR_SHARED_DIR) / "data" / "images" / name; }

#define REQUIRE_SHARED(path)                                               \
    do {                                                                   \
        if (!fs::exists(path)) GTEST_SKIP() << "missing shared image " << (path); \
    } while (0)

std::map<mavr::Label, std::int64_t> histogram(const LabelImage& image) {
    std::map<mavr::Label, std::int64_t> h;
    for (auto v : image.values) ++h[v];
    return h;
}

const std::vector<std::string> kSharedImages = {
    "12323.inr", "20012323.inr", "40420.inr", "420.inr", "quadDomainCube.inr", "cleaver_spheres_argmax.inr.gz",
    "mickey.nrrd", "mickey.inr.gz", "example_seg_mr.nii.gz", "totalseg.nii.gz",
    "totalsegmentator_example_seg_mr.inr.gz", "totalsegmentator_totalseg.inr.gz", "liver_crop.inr.gz"};

}  // namespace

// ============================================================ INR

TEST(InrReader, ReadsUint8LittleEndianWithOriginAndSpacing) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d);
    const auto path = dir / "a.inr";
    write_file(path, make_inr(d, "unsigned fixed", 8, "decm", samples<std::uint8_t>(values, false),
                              "VX=0.5\nVY=2\nVZ=3.25\nTX=1\nTY=-2\nTZ=7.5\n#GEOMETRY=CARTESIAN\nSCALE=2**0\n"));
    const auto image = mavr::read_label_image(path);
    expect_values(image, d, values);
    expect_vec(image.spacing, Vec3(0.5, 2, 3.25));
    expect_vec(image.origin, Vec3(1, -2, 7.5));
    EXPECT_TRUE(image.direction.isIdentity());
}

TEST(InrReader, ReadsBigEndianSignedAndWideTypes) {
    TempDir dir;
    const Dims d{3, 4, 5};
    auto values = test_values(d, 300);
    values[7] = -1234;
    const auto p16 = dir / "s16.inr";
    write_file(p16, make_inr(d, "signed fixed", 16, "sun", samples<std::int16_t>(values, true)));
    expect_values(mavr::read_label_image(p16), d, values);
    const auto p32 = dir / "u32.inr";
    values[7] = 70000;
    write_file(p32, make_inr(d, "unsigned fixed", 32, "sgi", samples<std::uint32_t>(values, true)));
    expect_values(mavr::read_label_image(p32), d, values);
    const auto p64 = dir / "s64.inr";
    write_file(p64, make_inr(d, "signed fixed", 64, "pc", samples<std::int64_t>(values, false)));
    expect_values(mavr::read_label_image(p64), d, values);
}

TEST(InrReader, ReadsFloatVoxelsWithIntegralValuesAndGzip) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 10);
    const auto path = dir / "f.inr.gz";
    write_file(path, deflate_bytes(make_inr(d, "float", 32, "decm", samples<float>(values, false)), true));
    expect_values(mavr::read_label_image(path), d, values);
    const auto p64 = dir / "f64.inr";
    write_file(p64, make_inr(d, "float", 64, "sun", samples<double>(values, true)));
    expect_values(mavr::read_label_image(p64), d, values);
    const auto scalar = mavr::read_scalar_image(p64);
    EXPECT_FLOAT_EQ(scalar.values[5], static_cast<float>(values[5]));
}

TEST(InrReader, RejectsNonIntegralFloatLabelsNamingTheVoxel) {
    TempDir dir;
    const Dims d{3, 4, 5};
    auto values = test_values(d);
    values[1 + 3 * 2 + 12 * 3] = 2.5;  // voxel (1,2,3)
    const auto path = dir / "frac.inr";
    write_file(path, make_inr(d, "float", 32, "decm", samples<float>(values, false)));
    expect_read_error(path, "voxel (1,2,3)");
    const auto scalar = mavr::read_scalar_image(path);
    EXPECT_FLOAT_EQ(scalar.at(1, 2, 3), 2.5f);
}

TEST(InrReader, ReadsHeadersLongerThanOneBlock) {
    TempDir dir;
    const Dims d{2, 2, 2};
    const auto values = test_values(d);
    std::string comments;
    for (int c = 0; c < 20; ++c) comments += "#a long comment line to fill more than one block\n";
    const auto path = dir / "long.inr";
    const auto bytes = make_inr(d, "unsigned fixed", 8, "decm", samples<std::uint8_t>(values, false), comments);
    ASSERT_EQ((bytes.size() - 8) % 256, 0u);
    ASSERT_GT(bytes.size(), 512u);
    write_file(path, bytes);
    expect_values(mavr::read_label_image(path), d, values);
}

TEST(InrReader, MalformedFilesThrowErrorsNamingTheFile) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto data = samples<std::uint8_t>(test_values(d), false);
    auto write = [&](const std::string& name, const Bytes& b) {
        write_file(dir / name, b);
        return dir / name;
    };
    Bytes bad_magic = make_inr(d, "unsigned fixed", 8, "decm", data);
    bad_magic[1] = 'X';
    expect_read_error(write("magic.inr", bad_magic), "not an INRIA image");
    expect_read_error(write("vdim.inr", make_inr(d, "unsigned fixed", 8, "decm", data, "VDIM=3\n")), "VDIM=3");
    expect_read_error(write("type.inr", make_inr(d, "complex", 8, "decm", data)), "unsupported voxel type");
    expect_read_error(write("pix.inr", make_inr(d, "float", 16, "decm", data)), "PIXSIZE=16");
    expect_read_error(write("cpu.inr", make_inr(d, "unsigned fixed", 8, "vax", data)), "unknown CPU");
    expect_read_error(write("dim.inr", make_inr({3, 0, 5}, "unsigned fixed", 8, "decm", data)), "at least 1");
    expect_read_error(write("dimtxt.inr", make_inr(d, "unsigned fixed", 8, "decm", data, "XDIM=abc\n")),
                      "header line");
    const auto full = make_inr(d, "unsigned fixed", 8, "decm", data);
    expect_read_error(write("trunc.inr", Bytes(full.begin(), full.end() - 10)), "data ends at byte 306");
    expect_read_error(write("trunchdr.inr", Bytes(full.begin(), full.begin() + 100)), "header ends at byte 100");
    const auto gz = deflate_bytes(full, true);
    expect_read_error(write("trunc.inr.gz", Bytes(gz.begin(), gz.begin() + static_cast<long>(gz.size() / 2))),
                      "ends");
    expect_read_error(write("huge.inr", make_inr({100000, 100000, 100000}, "unsigned fixed", 8, "decm", data)),
                      "exceeds the limit");
    expect_read_error(write("lying.inr", make_inr({1000, 1000, 1000}, "unsigned fixed", 32, "decm", data)),
                      "expected 4000000000 bytes of voxels");
    expect_read_error(write("lying.inr.gz", deflate_bytes(make_inr({1000, 1000, 1000}, "unsigned fixed", 32, "decm",
                                                                   data), true)),
                      "expected 4000000000 bytes of voxels");
    expect_read_error(write("wrap.inr", make_inr({std::int64_t{1} << 32, 1, std::int64_t{1} << 32}, "unsigned fixed", 8,
                                                 "decm", data)),
                      "exceeds the limit of 2^32 voxels");
    expect_read_error(dir / "missing.inr", "cannot open");
    expect_read_error(write("x.unknown", full), "unknown image format");
}

// ============================================================ NIfTI-1

TEST(NiftiReader, ReadsPixdimPlacementWithoutForms) {
    TempDir dir;
    NiftiSpec s;
    s.pixdim = {1, 0.5f, 2, 3};
    const auto values = test_values(s.dims);
    const auto path = dir / "a.nii";
    write_file(path, make_nii(s, samples<std::uint8_t>(values, false)));
    const auto image = mavr::read_label_image(path);
    expect_values(image, s.dims, values);
    expect_vec(image.spacing, Vec3(0.5, 2, 3));
    expect_vec(image.origin, Vec3(0, 0, 0));
    EXPECT_TRUE(image.direction.isIdentity());
}

TEST(NiftiReader, ReadsEveryIntegerTypeBothEndiannesses) {
    TempDir dir;
    auto values = test_values({3, 4, 5}, 100);
    struct Case {
        std::int16_t code, bits;
        std::function<Bytes(bool)> data;
    };
    const std::vector<Case> cases = {
        {2, 8, [&](bool be) { return samples<std::uint8_t>(values, be); }},
        {256, 8, [&](bool be) { return samples<std::int8_t>(values, be); }},
        {4, 16, [&](bool be) { return samples<std::int16_t>(values, be); }},
        {512, 16, [&](bool be) { return samples<std::uint16_t>(values, be); }},
        {8, 32, [&](bool be) { return samples<std::int32_t>(values, be); }},
        {768, 32, [&](bool be) { return samples<std::uint32_t>(values, be); }},
        {1024, 64, [&](bool be) { return samples<std::int64_t>(values, be); }},
        {1280, 64, [&](bool be) { return samples<std::uint64_t>(values, be); }},
        {16, 32, [&](bool be) { return samples<float>(values, be); }},
        {64, 64, [&](bool be) { return samples<double>(values, be); }},
    };
    for (const auto& c : cases)
        for (bool be : {false, true}) {
            NiftiSpec s;
            s.datatype = c.code;
            s.bitpix = c.bits;
            s.big_endian = be;
            const auto path = dir / fmt::format("t{}_{}.nii", c.code, be);
            write_file(path, make_nii(s, c.data(be)));
            SCOPED_TRACE(path.string());
            expect_values(mavr::read_label_image(path), s.dims, values);
        }
}

TEST(NiftiReader, SformGivesSpacingDirectionAndOrigin) {
    TempDir dir;
    NiftiSpec s;
    s.sform_code = 2;
    s.qform_code = 1;  // ignored: sform wins
    s.quatern = {0, 0, 1, 50, 50, 50};
    // x = -2 i + 10, y = 3 k - 5, z = 4 j + 1 (a permutation with a flip)
    s.srow = {-2, 0, 0, 10, 0, 0, 3, -5, 0, 4, 0, 1};
    const auto values = test_values(s.dims);
    const auto path = dir / "s.nii.gz";
    write_file(path, deflate_bytes(make_nii(s, samples<std::uint8_t>(values, false)), true));
    const auto image = mavr::read_label_image(path);
    expect_values(image, s.dims, values);
    expect_vec(image.spacing, Vec3(2, 4, 3));
    expect_vec(image.origin, Vec3(10, -5, 1));
    expect_vec(image.to_physical(Vec3(1, 2, 3)), Vec3(-2 * 1 + 10, 3 * 3 - 5, 4 * 2 + 1));
}

TEST(NiftiReader, QformQuaternionRotation) {
    TempDir dir;
    NiftiSpec s;
    s.qform_code = 1;
    s.pixdim = {1, 2, 3, 4};
    const float h = static_cast<float>(std::sqrt(0.5));
    s.quatern = {0, 0, h, 10, 20, 30};  // 90 degrees about z: x -> y, y -> -x
    const auto values = test_values(s.dims);
    const auto path = dir / "q.nii";
    write_file(path, make_nii(s, samples<std::uint8_t>(values, false)));
    const auto image = mavr::read_label_image(path);
    expect_vec(image.spacing, Vec3(2, 3, 4));
    expect_vec(image.origin, Vec3(10, 20, 30));
    // voxel (1,2,3): i*dx along +y, j*dy along -x, k*dz along z
    expect_vec(image.to_physical(Vec3(1, 2, 3)), Vec3(10 - 2 * 3, 20 + 1 * 2, 30 + 3 * 4), 1e-5);

    s.pixdim[0] = -1;  // qfac -1 mirrors the third axis
    const auto mirrored = dir / "qm.nii";
    write_file(mirrored, make_nii(s, samples<std::uint8_t>(values, false)));
    const auto m = mavr::read_label_image(mirrored);
    expect_vec(m.to_physical(Vec3(1, 2, 3)), Vec3(10 - 2 * 3, 20 + 1 * 2, 30 - 3 * 4), 1e-5);
    EXPECT_LT(m.direction.determinant(), 0);
}

TEST(NiftiReader, AppliesSclSlopeAndRejectsNonIntegralResults) {
    TempDir dir;
    NiftiSpec s;
    s.slope = 2;
    s.inter = 1;
    const auto values = test_values(s.dims);
    const auto path = dir / "scaled.nii";
    write_file(path, make_nii(s, samples<std::uint8_t>(values, false)));
    std::vector<double> scaled;
    for (auto v : values) scaled.push_back(2 * v + 1);
    expect_values(mavr::read_label_image(path), s.dims, scaled);
    s.slope = 0.5f;
    s.inter = 0;
    const auto half = dir / "half.nii";
    write_file(half, make_nii(s, samples<std::uint8_t>(values, false)));
    expect_read_error(half, "not an integer label");
    EXPECT_FLOAT_EQ(mavr::read_scalar_image(half).values[1], 0.5f);
}

TEST(NiftiReader, ReadsHdrImgPair) {
    TempDir dir;
    NiftiSpec s;
    s.magic = std::string("ni1\0", 4);
    s.vox_offset = 0;
    s.big_endian = true;
    s.datatype = 512;
    s.bitpix = 16;
    const auto values = test_values(s.dims, 1000);
    write_file(dir / "pair.hdr", nifti_header(s));
    write_file(dir / "pair.img", samples<std::uint16_t>(values, true));
    expect_values(mavr::read_label_image(dir / "pair.hdr"), s.dims, values);
}

TEST(NiftiReader, MalformedFilesThrowErrorsNamingTheFile) {
    TempDir dir;
    const auto data = samples<std::uint8_t>(test_values({3, 4, 5}), false);
    auto write = [&](const std::string& name, const NiftiSpec& s, const Bytes& d) {
        write_file(dir / name, make_nii(s, d));
        return dir / name;
    };
    NiftiSpec s;
    {
        auto b = s;
        b.sizeof_hdr = 123;
        expect_read_error(write("size.nii", b, data), "sizeof_hdr is 123");
    }
    {
        auto b = s;
        b.sizeof_hdr = 540;
        expect_read_error(write("n2.nii", b, data), "NIfTI-2");
    }
    {
        auto b = s;
        b.magic = "abc";
        b.magic.push_back('\0');
        expect_read_error(write("magic.nii", b, data), "byte 344");
    }
    {
        auto b = s;
        b.datatype = 128;  // RGB
        b.bitpix = 24;
        expect_read_error(write("rgb.nii", b, data), "unsupported datatype 128");
    }
    {
        auto b = s;
        b.bitpix = 16;
        expect_read_error(write("bitpix.nii", b, data), "bitpix 16");
    }
    {
        auto b = s;
        b.dims = {3, -4, 5};
        expect_read_error(write("dims.nii", b, data), "dim[2] = -4");
    }
    {
        Bytes bytes = make_nii(s, data);
        put<float>(bytes, 108, 100.0f, false);
        write_file(dir / "offset.nii", bytes);
        expect_read_error(dir / "offset.nii", "byte 108: vox_offset 100");
        put<float>(bytes, 108, 1e6f, false);
        write_file(dir / "far.nii", bytes);
        expect_read_error(dir / "far.nii", "before vox_offset 1000000");
    }
    {
        auto b = s;
        b.sform_code = 1;  // all-zero srow
        expect_read_error(write("sform.nii", b, data), "sform");
    }
    expect_read_error(write("trunc.nii", s, Bytes(data.begin(), data.end() - 1)), "data ends at byte 411");
    const auto full = make_nii(s, data);
    write_file(dir / "hdr.nii", Bytes(full.begin(), full.begin() + 200));
    expect_read_error(dir / "hdr.nii", "header ends at byte 200");
    const auto gz = deflate_bytes(full, true);
    write_file(dir / "trunc.nii.gz", Bytes(gz.begin(), gz.end() - 12));
    expect_read_error(dir / "trunc.nii.gz", "trunc.nii.gz");
    Bytes corrupt = gz;
    corrupt[corrupt.size() - 6] ^= 0xff;  // the CRC / length trailer
    write_file(dir / "crc.nii.gz", corrupt);
    expect_read_error(dir / "crc.nii.gz", "corrupt compressed data");
    {
        auto b = s;
        b.dims = {3, 4, 5};
        NiftiSpec four = b;
        Bytes h = make_nii(four, data);
        put<std::int16_t>(h, 40, 4, false);
        put<std::int16_t>(h, 48, 2, false);
        write_file(dir / "4d.nii", h);
        expect_read_error(dir / "4d.nii", "only 3D");
    }
}

// ============================================================ NRRD

TEST(NrrdReader, ReadsRawLittleAndBigEndian) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 1000);
    const auto little = dir / "l.nrrd";
    write_file(little, make_nrrd(d, "unsigned short", "raw", "endian: little\nspacings: 0.5 1 2\n",
                                 samples<std::uint16_t>(values, false)));
    const auto a = mavr::read_label_image(little);
    expect_values(a, d, values);
    expect_vec(a.spacing, Vec3(0.5, 1, 2));
    const auto big = dir / "b.nrrd";
    write_file(big, make_nrrd(d, "int32", "raw", "endian: big\n", samples<std::int32_t>(values, true)));
    expect_values(mavr::read_label_image(big), d, values);
}

TEST(NrrdReader, ReadsSpaceDirectionsAndOrigin) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d);
    const auto path = dir / "s.nrrd";
    write_file(path, make_nrrd(d, "uchar", "raw",
                               "space: left-posterior-superior\nspace directions: (0,2,0) (-3,0,0) (0,0,0.5)\n"
                               "space origin: (1, 2, 3)\nkinds: domain domain domain\n",
                               samples<std::uint8_t>(values, false)));
    const auto image = mavr::read_label_image(path);
    expect_values(image, d, values);
    expect_vec(image.spacing, Vec3(2, 3, 0.5));
    expect_vec(image.origin, Vec3(1, 2, 3));
    expect_vec(image.to_physical(Vec3(1, 1, 2)), Vec3(1 - 3, 2 + 2, 3 + 1));
}

TEST(NrrdReader, ReadsGzipAndAsciiEncodings) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 500);
    const auto gz = dir / "g.nrrd";
    write_file(gz, make_nrrd(d, "short", "gzip", "endian: big\n", deflate_bytes(samples<std::int16_t>(values, true), true)));
    expect_values(mavr::read_label_image(gz), d, values);
    std::string text;
    for (auto v : values) text += fmt::format("{}\n", v);
    const auto ascii = dir / "a.nrrd";
    write_file(ascii, make_nrrd(d, "int", "ascii", "", to_bytes(text)));
    expect_values(mavr::read_label_image(ascii), d, values);
}

TEST(NrrdReader, ReadsDetachedHeaders) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 300);
    write_file(dir / "d.raw", concat(to_bytes("skip this line\n"), samples<std::uint16_t>(values, false)));
    write_file(dir / "d.nhdr", to_bytes("NRRD0004\ntype: uint16\ndimension: 3\nsizes: 3 4 5\nencoding: raw\n"
                                        "endian: little\nline skip: 1\ndata file: d.raw\n"));
    expect_values(mavr::read_label_image(dir / "d.nhdr"), d, values);
    write_file(dir / "e.raw.gz", deflate_bytes(samples<std::uint16_t>(values, false), true));
    write_file(dir / "e.nhdr", to_bytes("NRRD0005\ntype: uint16\ndimension: 3\nsizes: 3 4 5\nencoding: gz\n"
                                        "endian: little\ndatafile: ./e.raw.gz\n"));
    expect_values(mavr::read_label_image(dir / "e.nhdr"), d, values);
    write_file(dir / "f.raw", concat(to_bytes("some header of 23 bytes"), samples<std::uint16_t>(values, true)));
    write_file(dir / "f.nhdr", to_bytes("NRRD0004\ntype: uint16\ndimension: 3\nsizes: 3 4 5\nencoding: raw\n"
                                        "endian: big\nbyte skip: -1\ndata file: f.raw\n"));
    expect_values(mavr::read_label_image(dir / "f.nhdr"), d, values);
}

TEST(NrrdReader, MalformedFilesThrowErrorsNamingTheFile) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto data = samples<std::uint8_t>(test_values(d), false);
    auto write = [&](const std::string& name, const Bytes& b) {
        write_file(dir / name, b);
        return dir / name;
    };
    expect_read_error(write("enc.nrrd", make_nrrd(d, "uchar", "bz2", "", data)),
                      "header line 6: unknown encoding 'bz2'");
    expect_read_error(write("type.nrrd", make_nrrd(d, "block", "raw", "", data)), "unknown type 'block'");
    expect_read_error(write("magic.nrrd", concat(to_bytes("NRRX0004\n\n"), data)), "not a NRRD file");
    expect_read_error(write("dim.nrrd", concat(to_bytes("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 3 4 5\n"
                                                        "encoding: raw\n\n"),
                                               data)),
                      "dimension '4'");
    expect_read_error(write("sizes.nrrd", make_nrrd({3, 0, 5}, "uchar", "raw", "", data)),
                      "'sizes': '0' is not a positive integer");
    expect_read_error(write("sizes2.nrrd", concat(to_bytes("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 4\n"
                                                           "encoding: raw\n\n"),
                                                  data)),
                      "header line 4: 'sizes' needs 3 values, found 2");
    expect_read_error(write("noendian.nrrd", make_nrrd(d, "short", "raw", "", data)), "endian");
    expect_read_error(write("dirs.nrrd", make_nrrd(d, "uchar", "raw", "space directions: (1,0,0) (0,1,0)\n", data)),
                      "needs 3 vectors");
    expect_read_error(write("trunc.nrrd", make_nrrd(d, "uchar", "raw", "", Bytes(data.begin(), data.end() - 5))),
                      "data ends at byte");
    const auto gz = deflate_bytes(data, true);
    expect_read_error(write("truncgz.nrrd", make_nrrd(d, "uchar", "gzip", "", Bytes(gz.begin(), gz.end() - 20))),
                      "truncgz.nrrd");
    std::string text = "1 2 x";
    for (int v = 3; v < 60; ++v) text += " 4";
    expect_read_error(write("ascii.nrrd", make_nrrd(d, "uchar", "ascii", "", to_bytes(text))),
                      "ascii value 2 is not an integer: 'x'");
    expect_read_error(write("short.nrrd", make_nrrd(d, "uchar", "ascii", "", to_bytes("1 2 3"))), "cannot hold");
    expect_read_error(write("detached.nhdr", to_bytes("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 3 4 5\n"
                                                      "encoding: raw\ndata file: nowhere.raw\n")),
                      "nowhere.raw");
}

// ============================================================ MetaImage

TEST(MetaImageReader, ReadsLocalDataWithPlacement) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d);
    const auto path = dir / "a.mha";
    write_file(path, make_mha(d, "MET_UCHAR",
                              "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementSpacing = 1 2 3\n"
                              "Offset = 4 5 6\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nAnatomicalOrientation = RAI\n",
                              samples<std::uint8_t>(values, false)));
    const auto image = mavr::read_label_image(path);
    expect_values(image, d, values);
    expect_vec(image.spacing, Vec3(1, 2, 3));
    expect_vec(image.origin, Vec3(4, 5, 6));
    // axis x along (0,1,0), axis y along (-1,0,0)
    expect_vec(image.to_physical(Vec3(1, 1, 1)), Vec3(4 - 2, 5 + 1, 6 + 3));
}

TEST(MetaImageReader, ReadsBigEndianCompressedAndDetached) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 700);
    const auto msb = dir / "msb.mha";
    write_file(msb, make_mha(d, "MET_SHORT", "ElementByteOrderMSB = True\n", samples<std::int16_t>(values, true)));
    expect_values(mavr::read_label_image(msb), d, values);
    const auto z = dir / "z.mha";
    const auto compressed = deflate_bytes(samples<std::uint32_t>(values, false), false);
    write_file(z, make_mha(d, "MET_UINT", fmt::format("CompressedData = True\nCompressedDataSize = {}\n", compressed.size()),
                           compressed));
    expect_values(mavr::read_label_image(z), d, values);
    write_file(dir / "m.raw", samples<double>(values, true));
    write_file(dir / "m.mhd", make_mha(d, "MET_DOUBLE", "BinaryDataByteOrderMSB = True\n", {}, "m.raw"));
    expect_values(mavr::read_label_image(dir / "m.mhd"), d, values);
    write_file(dir / "l.raw", samples<std::int64_t>(values, false));
    write_file(dir / "l.mhd", make_mha(d, "MET_LONG_LONG", "", {}, "l.raw"));
    expect_values(mavr::read_label_image(dir / "l.mhd"), d, values);
}

TEST(MetaImageReader, MalformedFilesThrowErrorsNamingTheFile) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto data = samples<std::uint8_t>(test_values(d), false);
    auto write = [&](const std::string& name, const Bytes& b) {
        write_file(dir / name, b);
        return dir / name;
    };
    expect_read_error(write("type.mha", make_mha(d, "MET_STRING", "", data)), "unsupported ElementType 'MET_STRING'");
    expect_read_error(write("magic.mha", concat(to_bytes("Hello world\n"), data)), "header line 1");
    expect_read_error(write("ndims.mha", concat(to_bytes("NDims = 2\nDimSize = 3 4\nElementType = MET_UCHAR\n"
                                                         "ElementDataFile = LOCAL\n"),
                                                data)),
                      "NDims '2'");
    expect_read_error(write("nodata.mha", to_bytes("NDims = 3\nDimSize = 3 4 5\nElementType = MET_UCHAR\n")),
                      "ElementDataFile");
    expect_read_error(write("dims.mha", make_mha({3, -4, 5}, "MET_UCHAR", "", data)),
                      "DimSize: '-4' is not a positive integer");
    expect_read_error(write("dims2.mha", concat(to_bytes("NDims = 3\nDimSize = 3 4\nElementType = MET_UCHAR\n"
                                                         "ElementDataFile = LOCAL\n"),
                                                data)),
                      "header line 2: DimSize needs 3 values, found 2");
    expect_read_error(write("trunc.mha", make_mha(d, "MET_UCHAR", "", Bytes(data.begin(), data.end() - 1))),
                      "data ends at byte");
    const auto z = deflate_bytes(data, false);
    expect_read_error(write("truncz.mha", make_mha(d, "MET_UCHAR", "CompressedData = True\n",
                                                   Bytes(z.begin(), z.begin() + 5))),
                      "truncz.mha");
    expect_read_error(write("chan.mha", make_mha(d, "MET_UCHAR", "ElementNumberOfChannels = 3\n", data)),
                      "ElementNumberOfChannels");
    expect_read_error(write("spacing.mha", make_mha(d, "MET_UCHAR", "ElementSpacing = 1 0 1\n", data)),
                      "spacing");
    expect_read_error(write("sing.mha", make_mha(d, "MET_UCHAR", "TransformMatrix = 1 0 0 1 0 0 0 0 1\n", data)),
                      "singular");
}

// ============================================================ robustness

TEST(ImageReaders, RandomTruncationsAndByteFlipsNeverCrash) {
    TempDir dir;
    const Dims d{3, 4, 5};
    const auto values = test_values(d, 200);
    NiftiSpec nii;
    nii.datatype = 512;
    nii.bitpix = 16;
    nii.qform_code = 1;
    nii.quatern = {0, 0, 0.7071f, 1, 2, 3};
    std::vector<std::pair<std::string, Bytes>> fixtures = {
        {"f.inr", make_inr(d, "unsigned fixed", 16, "sun", samples<std::uint16_t>(values, true), "VX=2\nTX=1\n")},
        {"f.inr.gz", deflate_bytes(make_inr(d, "float", 32, "decm", samples<float>(values, false)), true)},
        {"f.nii", make_nii(nii, samples<std::uint16_t>(values, false))},
        {"f.nii.gz", deflate_bytes(make_nii(nii, samples<std::uint16_t>(values, false)), true)},
        {"f.nrrd", make_nrrd(d, "ushort", "raw", "endian: big\nspace directions: (1,0,0) (0,2,0) (0,0,3)\n"
                                                 "space origin: (1,2,3)\n",
                             samples<std::uint16_t>(values, true))},
        {"g.nrrd", make_nrrd(d, "ushort", "gzip", "endian: little\n", deflate_bytes(samples<std::uint16_t>(values, false), true))},
        {"a.nrrd", make_nrrd(d, "int", "ascii", "", to_bytes("1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 "
                                                             "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 "
                                                             "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20"))},
        {"f.mha", make_mha(d, "MET_USHORT", "ElementSpacing = 1 2 3\nOffset = 1 2 3\n", samples<std::uint16_t>(values, false))},
        {"z.mha", make_mha(d, "MET_USHORT", "CompressedData = True\n",
                           deflate_bytes(samples<std::uint16_t>(values, false), false))},
    };
    std::mt19937 rng(12345);
    int read_ok = 0, errors = 0;
    for (const auto& [name, bytes] : fixtures) {
        const auto path = dir / name;
        write_file(path, bytes);
        ASSERT_NO_THROW((void)mavr::read_label_image(path)) << name;
        for (int trial = 0; trial < 120; ++trial) {
            Bytes mutated = bytes;
            if (trial % 3 == 0) {
                mutated.resize(std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(rng));
            } else {
                const int flips = 1 + trial % 4;
                for (int f = 0; f < flips; ++f) {
                    // Mostly in the header, where the structure is.
                    const std::size_t limit = (trial % 2 == 0) ? std::min<std::size_t>(bytes.size(), 400) : bytes.size();
                    const auto at = std::uniform_int_distribution<std::size_t>(0, limit - 1)(rng);
                    mutated[at] = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(rng));
                }
            }
            write_file(path, mutated);
            try {
                (void)mavr::read_label_image(path);
                ++read_ok;
            } catch (const mavr::Error& e) {
                ++errors;
                EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " trial " << trial << ": not a mavr::Error: " << e.what();
            }
        }
    }
    EXPECT_GT(errors, 100);
    EXPECT_GT(read_ok, 10);
}

// ============================================================ shared images

TEST(SharedImages, AllRead) {
    for (const auto& name : kSharedImages) {
        const auto path = shared_image(name);
        if (!fs::exists(path)) GTEST_SKIP() << "missing shared image " << path;
        SCOPED_TRACE(name);
        const auto image = mavr::read_label_image(path);
        EXPECT_EQ(image.values.size(), static_cast<std::size_t>(image.dims[0] * image.dims[1] * image.dims[2]));
        EXPECT_GE(histogram(image).size(), 2u);
    }
}

TEST(SharedImages, KnownContents) {
    const auto quad = shared_image("quadDomainCube.inr");
    REQUIRE_SHARED(quad);
    const auto q = mavr::read_label_image(quad);
    EXPECT_EQ(q.dims, (Dims{32, 32, 32}));
    EXPECT_EQ(histogram(q).size(), 5u);

    const auto mickey = mavr::read_label_image(shared_image("mickey.nrrd"));
    EXPECT_EQ(mickey.dims, (Dims{63, 63, 63}));
    const auto h = histogram(mickey);
    EXPECT_EQ(h.begin()->first, 1);
    EXPECT_EQ(h.rbegin()->first, 5);
    EXPECT_EQ(h.size(), 5u);

    const auto liver = mavr::read_label_image(shared_image("liver_crop.inr.gz"));
    EXPECT_EQ(liver.dims, (Dims{336, 281, 138}));
    expect_vec(liver.spacing, Vec3(0.617188, 0.617188, 1.33333));
    std::set<mavr::Label> labels;
    for (const auto& [l, n] : histogram(liver)) labels.insert(l);
    EXPECT_TRUE(labels.count(0) && labels.count(85) && labels.count(127) && labels.count(255));

    // example_seg_mr.nii.gz: sform diag(-3, -3, 3) with an offset.
    const auto mr = mavr::read_label_image(shared_image("example_seg_mr.nii.gz"));
    EXPECT_EQ(mr.dims, (Dims{117, 91, 20}));
    expect_vec(mr.spacing, Vec3(3, 3, 3));
    expect_vec(mr.direction.diagonal(), Vec3(-1, -1, 1));
    expect_vec(mr.origin, Vec3(168.59963989257812, 166.35943603515625, 28.989641189575195), 1e-4);
}

TEST(SharedImages, NiftiAndInrVersionsAgree) {
    const std::pair<std::string, std::string> pairs[] = {
        {"example_seg_mr.nii.gz", "totalsegmentator_example_seg_mr.inr.gz"},
        {"totalseg.nii.gz", "totalsegmentator_totalseg.inr.gz"},
        {"mickey.nrrd", "mickey.inr.gz"},
    };
    for (const auto& [a, b] : pairs) {
        REQUIRE_SHARED(shared_image(a));
        REQUIRE_SHARED(shared_image(b));
        SCOPED_TRACE(a + " vs " + b);
        const auto x = mavr::read_label_image(shared_image(a));
        const auto y = mavr::read_label_image(shared_image(b));
        EXPECT_EQ(x.dims, y.dims);
        EXPECT_EQ(histogram(x), histogram(y));
    }
}

// ============================================================ naive mesh

TEST(NaiveMesh, SingleVoxelHasFivePositiveTetsOnItsCorners) {
    LabelImage image;
    image.dims = {1, 1, 1};
    image.values = {7};
    image.spacing = Vec3(1, 2, 3);
    image.origin = Vec3(10, 0, 0);
    const auto mesh = mavr::naive_mesh(image);
    ASSERT_EQ(mesh.points.size(), 8u);
    ASSERT_EQ(mesh.tets.size(), 5u);
    expect_vec(mesh.points[0], Vec3(9.5, -1, -1.5));
    expect_vec(mesh.points[7], Vec3(10.5, 1, 1.5));
    check_naive_mesh(image, {}, mesh);
    for (auto l : mesh.tet_labels) EXPECT_EQ(l, 7);
}

TEST(NaiveMesh, ConformsOnASyntheticImage) {
    LabelImage image;
    image.dims = {7, 6, 5};
    std::mt19937 rng(7);
    for (int n = 0; n < 7 * 6 * 5; ++n) image.values.push_back(std::uniform_int_distribution<int>(0, 3)(rng));
    for (bool crop : {true, false}) {
        NaiveMeshOptions o;
        o.crop = crop;
        SCOPED_TRACE(crop);
        check_naive_mesh(image, o, mavr::naive_mesh(image, o));
    }
}

TEST(NaiveMesh, PositiveOrientationUnderMirroringAndRotation) {
    LabelImage image;
    image.dims = {4, 3, 5};
    for (int n = 0; n < 60; ++n) image.values.push_back(n % 3);
    image.spacing = Vec3(0.5, 2, 1.5);
    Eigen::Matrix3d mirror = Eigen::Matrix3d::Identity();
    mirror(0, 0) = -1;  // determinant -1
    Eigen::Matrix3d rotation;
    rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    Eigen::Matrix3d skew;  // not orthogonal, mirrored
    skew << 1, 0.3, 0, 0, 1, 0, 0, 0.2, -1;
    skew.col(1).normalize();
    skew.col(2).normalize();
    for (const Eigen::Matrix3d& dir : {mirror, rotation, Eigen::Matrix3d(mirror * rotation), skew}) {
        image.direction = dir;
        SCOPED_TRACE(dir.determinant());
        check_naive_mesh(image, {}, mavr::naive_mesh(image));
    }
}

TEST(NaiveMesh, SharedImages) {
    for (const auto& name : kSharedImages) {
        if (name == "liver_crop.inr.gz") continue;  // its own test below
        const auto path = shared_image(name);
        if (!fs::exists(path)) GTEST_SKIP() << "missing shared image " << path;
        SCOPED_TRACE(name);
        const auto image = mavr::read_label_image(path);
        NaiveMeshOptions o;
        if (name.starts_with("mickey") || name.starts_with("cleaver")) o.background = 1;
        check_naive_mesh(image, o, mavr::naive_mesh(image, o));
    }
}

TEST(NaiveMesh, TwoByTwoImagesUncropped) {
    for (const auto& name : {"12323.inr", "20012323.inr", "40420.inr", "420.inr"}) {
        const auto path = shared_image(name);
        REQUIRE_SHARED(path);
        SCOPED_TRACE(name);
        const auto image = mavr::read_label_image(path);
        ASSERT_EQ(image.dims, (Dims{2, 2, 2}));
        NaiveMeshOptions o;
        o.crop = false;
        const auto mesh = mavr::naive_mesh(image, o);
        EXPECT_EQ(mesh.tets.size(), 40u);
        EXPECT_EQ(mesh.points.size(), 27u);
        check_naive_mesh(image, o, mesh);
    }
}

TEST(NaiveMesh, LiverCropMeshesItsWholeLabeledBox) {
    // Timing lives in bench/, not here: this checks the large mesh's structure.
    const auto path = shared_image("liver_crop.inr.gz");
    REQUIRE_SHARED(path);
    const auto image = mavr::read_label_image(path);
    const auto mesh = mavr::naive_mesh(image);
    check_naive_mesh(image, {}, mesh, /*topology=*/false);

    // Full topology checks on a block of the liver image around its centre.
    LabelImage block;
    block.dims = {40, 40, 30};
    block.spacing = image.spacing;
    const Dims at{image.dims[0] / 2 - 20, image.dims[1] / 2 - 20, image.dims[2] / 2 - 15};
    block.origin = image.to_physical(Vec3(at[0], at[1], at[2]));
    for (std::int64_t k = 0; k < 30; ++k)
        for (std::int64_t j = 0; j < 40; ++j)
            for (std::int64_t i = 0; i < 40; ++i) block.values.push_back(image.at(at[0] + i, at[1] + j, at[2] + k));
    NaiveMeshOptions o;
    o.crop = false;
    check_naive_mesh(block, o, mavr::naive_mesh(block, o));
}

TEST(NaiveMesh, CropMarginAndClamping) {
    LabelImage image;
    image.dims = {10, 10, 10};
    image.values.assign(1000, 0);
    image.values[static_cast<std::size_t>(image.index(4, 5, 6))] = 3;
    image.values[static_cast<std::size_t>(image.index(5, 5, 6))] = 3;
    for (int margin : {0, 1, 3, 20}) {
        NaiveMeshOptions o;
        o.margin = margin;
        const auto mesh = mavr::naive_mesh(image, o);
        const Box b = expected_box(image, o);
        SCOPED_TRACE(margin);
        EXPECT_EQ(mesh.tets.size(), static_cast<std::size_t>(5 * b.voxels()));
        check_naive_mesh(image, o, mesh);
    }
    NaiveMeshOptions zero;
    zero.margin = 0;
    EXPECT_EQ(mavr::naive_mesh(image, zero).tets.size(), 10u);  // 2 voxels
    NaiveMeshOptions three;
    three.margin = 3;  // x: [1, 9), y: [2, 9), z: [3, 10) clamped
    EXPECT_EQ(mavr::naive_mesh(image, three).tets.size(), static_cast<std::size_t>(5 * 8 * 7 * 7));
    NaiveMeshOptions uncropped;
    uncropped.crop = false;
    EXPECT_EQ(mavr::naive_mesh(image, uncropped).tets.size(), 5000u);
    NaiveMeshOptions negative;
    negative.margin = -1;
    EXPECT_THROW((void)mavr::naive_mesh(image, negative), mavr::Error);
}

TEST(NaiveMesh, RelabelDropAndBackground) {
    LabelImage image;
    image.dims = {6, 5, 4};
    for (int n = 0; n < 120; ++n) image.values.push_back(1 + n % 4);  // labels 1..4, no 0
    {
        NaiveMeshOptions o;
        o.background = 1;
        const auto mesh = mavr::naive_mesh(image, o);
        std::set<mavr::Label> labels(mesh.tet_labels.begin(), mesh.tet_labels.end());
        EXPECT_EQ(labels, (std::set<mavr::Label>{0, 2, 3, 4}));
        check_naive_mesh(image, o, mesh);
    }
    {
        NaiveMeshOptions o;
        o.relabel = {{2, 20}, {3, 1}};  // relabel first, then background 1 also catches old 3
        o.background = 1;
        o.drop = {4};
        const auto mesh = mavr::naive_mesh(image, o);
        std::set<mavr::Label> labels(mesh.tet_labels.begin(), mesh.tet_labels.end());
        EXPECT_EQ(labels, (std::set<mavr::Label>{0, 20}));
        check_naive_mesh(image, o, mesh);
    }
    {
        NaiveMeshOptions o;
        o.drop = {1, 2, 3, 4};
        try {
            (void)mavr::naive_mesh(image, o);
            ADD_FAILURE() << "expected an Error";
        } catch (const mavr::Error& e) {
            EXPECT_NE(std::string(e.what()).find("no voxel with a label other than the background 0"),
                      std::string::npos)
                << e.what();
        }
    }
    {
        LabelImage wrong = image;
        wrong.values.pop_back();
        EXPECT_THROW((void)mavr::naive_mesh(wrong), mavr::Error);
    }
    {
        LabelImage negative = image;
        negative.values[3] = -5;
        EXPECT_THROW((void)mavr::naive_mesh(negative), mavr::Error);
        NaiveMeshOptions o;
        o.relabel = {{-5, 9}};
        EXPECT_NO_THROW((void)mavr::naive_mesh(negative, o));
    }
}

TEST(NaiveMesh, MickeyWithAmbientBackground) {
    const auto path = shared_image("mickey.nrrd");
    REQUIRE_SHARED(path);
    const auto image = mavr::read_label_image(path);
    NaiveMeshOptions o;
    o.background = 1;
    const auto mesh = mavr::naive_mesh(image, o);
    std::set<mavr::Label> labels(mesh.tet_labels.begin(), mesh.tet_labels.end());
    EXPECT_EQ(labels, (std::set<mavr::Label>{0, 2, 3, 4, 5}));
    const auto full = mavr::naive_mesh(image);  // background 0: every voxel is labeled, no crop possible
    EXPECT_EQ(full.tets.size(), static_cast<std::size_t>(5 * 63 * 63 * 63));
    EXPECT_LT(mesh.tets.size(), full.tets.size());
    check_naive_mesh(image, o, mesh);
}

TEST(NaiveMesh, LargeImageWithSmallBlobAllocatesOnlyTheBlob) {
    LabelImage image;
    image.dims = {256, 256, 256};
    image.values.assign(std::size_t{256} * 256 * 256, 0);
    for (std::int64_t k = 100; k < 104; ++k)
        for (std::int64_t j = 50; j < 55; ++j)
            for (std::int64_t i = 200; i < 206; ++i)
                if ((i + j + k) % 5 != 0) image.values[static_cast<std::size_t>(image.index(i, j, k))] = 2;
    NaiveMeshOptions o;  // margin 1
    const auto mesh = mavr::naive_mesh(image, o);
    EXPECT_EQ(mesh.tets.size(), static_cast<std::size_t>(5 * 8 * 7 * 6));
    EXPECT_EQ(mesh.points.size(), static_cast<std::size_t>(9 * 8 * 7));
    check_naive_mesh(image, o, mesh);
}
