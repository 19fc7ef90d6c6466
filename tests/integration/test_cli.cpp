// Integration tests: the `mavr` command line on real shared data, refereed by
// ../shared/tools/meshcheck (topology preserved, no inverted tets, quality),
// plus the command line's error handling and determinism.
#include <mavr/image.hpp>
#include <mavr/io.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path kShared = MAVR_SHARED_DIR;
const std::string kMavr = MAVR_BINARY;

struct CommandResult {
    int status = -1;
    std::string out;
};

CommandResult run(const std::string& command) {
    CommandResult r;
    FILE* p = popen((command + " 2>&1").c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
    const int s = pclose(p);
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    return r;
}

fs::path temp_dir() {
    const fs::path d = fs::temp_directory_path() / ("mavr_cli_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
}

bool have_referee() {
    return fs::exists(kShared / "tools/meshcheck") && run("/usr/bin/python3 -c 'import numpy, scipy'").status == 0;
}

nlohmann::json meshcheck(const std::string& args) {
    const CommandResult r = run("/usr/bin/python3 " + (kShared / "tools/meshcheck").string() + " " + args + " --json");
    const auto brace = r.out.find('{');
    if (brace == std::string::npos) return {};
    return nlohmann::json::parse(r.out.substr(brace), nullptr, false);
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

#define REQUIRE_SHARED()                                                        \
    if (!fs::exists(kShared / "data") || !have_referee()) GTEST_SKIP() << "no ../shared data or referee"

}  // namespace

// ---- remesh, refereed ------------------------------------------------------

struct RemeshCase {
    const char* input;
    const char* size;       // --size-rel S, or --size L for images
    double min_dihedral;    // a lower bound the output must reach
    double max_hausdorff = 0.1;  // interface distance bound, relative to the diagonal
    friend void PrintTo(const RemeshCase& c, std::ostream* os) { *os << c.input << " " << c.size; }
};

class RemeshRefereed : public ::testing::TestWithParam<RemeshCase> {};

TEST_P(RemeshRefereed, TopologyPreservedNoInvertedTetsAndQuality) {
    REQUIRE_SHARED();
    const auto& c = GetParam();
    const fs::path in = kShared / "data" / c.input;
    const fs::path dir = temp_dir();
    const fs::path out = dir / (fs::path(c.input).stem().string() + "_out.mesh");
    fs::path reference = in;
    if (mavr::is_image_path(in)) {  // referee against the naive mesh of the image
        reference = dir / (fs::path(c.input).stem().string() + "_naive.mesh");
        ASSERT_EQ(run(kMavr + " convert " + in.string() + " " + reference.string()).status, 0);
    }
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + out.string() + " " + c.size + " -q");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto verdict = meshcheck("compare " + reference.string() + " " + out.string());
    ASSERT_TRUE(verdict.is_object()) << "meshcheck could not read " << out;
    EXPECT_TRUE(verdict["topology_preserved"].get<bool>()) << verdict["signature_differences"].dump();
    EXPECT_EQ(verdict["output"]["inverted_or_flat"].get<int>(), 0);
    EXPECT_GE(verdict["output"]["dihedral_min"].get<double>(), c.min_dihedral);
    EXPECT_LT(verdict["hausdorff_rel_max"].get<double>(), c.max_hausdorff);
}

INSTANTIATE_TEST_SUITE_P(
    SharedInputs, RemeshRefereed,
    ::testing::Values(RemeshCase{"meshes/cgal_sphere.mesh", "--size-rel 1", 20.0},
                      RemeshCase{"meshes/cleaver_spheres.mesh", "--size-rel 1", 15.0},
                      // the ring's box ends: 1.5e-2 when the MLS blended both sides of their
                      // creases (meshcheck's floor on it: 6.8e-3)
                      RemeshCase{"meshes/selfintersecting_ring.mesh", "--size-rel 1", 15.0, 0.01},
                      RemeshCase{"meshes/ircad_tets_labled.mesh", "--size-rel 1", 5.0},
                      RemeshCase{"images/cleaver_spheres_argmax.inr.gz", "--size 2", 15.0},
                      RemeshCase{"images/12323.inr", "--size 100", 5.0, 0.5},  // 2x2x2 voxels: smoothing moves up to a voxel
                      // refined to an eighth of its voxels: far PSS projections flattened tets (0.0 degrees,
                      // 100 of them flat) before split_edge's floor
                      RemeshCase{"images/420.inr", "--size 12.5", 2.0, 0.5}),
    [](const auto& info) {
        std::string name = fs::path(info.param.input).stem().stem().string();
        for (auto& ch : name)
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        return name;
    });

TEST(RemeshCli, SameInputSameOutputByteForByte) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const std::string in = (kShared / "data/meshes/cleaver_spheres.mesh").string();
    ASSERT_EQ(run(kMavr + " remesh " + in + " -o " + (dir / "a.mesh").string() + " --size-rel 1 -q").status, 0);
    ASSERT_EQ(run(kMavr + " remesh " + in + " -o " + (dir / "b.mesh").string() + " --size-rel 1 -q").status, 0);
    EXPECT_EQ(slurp(dir / "a.mesh"), slurp(dir / "b.mesh"));
}

/// The faces between two different labels (the outside, label 0, included),
/// each as its sorted corner coordinates with the sorted label pair.
static std::set<std::array<double, 11>> interface_triangles(const mavr::MeshData& m) {
    std::map<std::array<std::uint32_t, 3>, std::vector<mavr::Label>> faces;
    for (std::size_t t = 0; t < m.tets.size(); ++t)
        for (int i = 0; i < 4; ++i) {
            std::array<std::uint32_t, 3> f{};
            for (int k = 0, j = 0; k < 4; ++k)
                if (k != i) f[j++] = m.tets[t][k];
            std::sort(f.begin(), f.end());
            faces[f].push_back(m.tet_labels[t]);
        }
    std::set<std::array<double, 11>> out;
    for (auto& [f, labels] : faces) {
        if (labels.size() == 1) labels.push_back(0);
        if (labels[0] == labels[1]) continue;
        std::array<std::array<double, 3>, 3> p{};
        for (int k = 0; k < 3; ++k) p[k] = {m.points[f[k]].x(), m.points[f[k]].y(), m.points[f[k]].z()};
        std::sort(p.begin(), p.end());
        out.insert({p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2], p[2][0], p[2][1], p[2][2],
                    double(std::min(labels[0], labels[1])), double(std::max(labels[0], labels[1]))});
    }
    return out;
}

TEST(RemeshCli, TetgenWorkerFailuresFallBackOrAreReported) {
    // The imaginary layer's TetGen runs in the mavr-tetgen worker found next to
    // the program (for a large boundary: hand.mesh's). A worker that cannot
    // read its job (another build's) leaves the run to the forked child: the
    // same mesh. One that crashes is reported, and the run goes on without the
    // layer.
    const std::string in = (kShared / "data/meshes/hand.mesh").string();
    if (!fs::exists(in)) GTEST_SKIP() << "no ../shared data";
    const fs::path dir = temp_dir() / "worker";
    fs::create_directories(dir);
    const fs::path program = dir / "mavr", worker = dir / "mavr-tetgen";
    fs::copy_file(kMavr, program, fs::copy_options::overwrite_existing);
    if (run(program.string() + " --help").status != 0) GTEST_SKIP() << dir << " does not let programs run";
    const std::string args = " remesh " + in + " --size-rel 4 --iterations 1 --cycles 0 -o ";
    const CommandResult normal = run(kMavr + args + (dir / "normal.mesh").string());
    ASSERT_EQ(normal.status, 0) << normal.out;
    EXPECT_NE(normal.out.find("imaginary layer built"), std::string::npos) << normal.out;

    std::ofstream(worker) << "#!/bin/sh\nexit 103\n";  // tetgen_process::kBadJob
    fs::permissions(worker, fs::perms::owner_all);
    const CommandResult refused = run(program.string() + args + (dir / "refused.mesh").string());
    ASSERT_EQ(refused.status, 0) << refused.out;
    EXPECT_NE(refused.out.find("imaginary layer built"), std::string::npos) << refused.out;
    EXPECT_EQ(slurp(dir / "refused.mesh"), slurp(dir / "normal.mesh"));

    std::ofstream(worker) << "#!/bin/sh\nkill -SEGV $$\n";
    fs::permissions(worker, fs::perms::owner_all);
    const CommandResult crashed = run(program.string() + args + (dir / "crashed.mesh").string());
    ASSERT_EQ(crashed.status, 0) << crashed.out;
    EXPECT_NE(crashed.out.find("TetGen crashed"), std::string::npos) << crashed.out;
    EXPECT_TRUE(fs::exists(dir / "crashed.mesh"));
}

TEST(RemeshCli, ProtectBoundariesKeepsEveryInterfaceFacet) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const std::string in = (kShared / "data/meshes/cleaver_spheres.mesh").string();
    const std::string out = (dir / "protected.mesh").string();
    ASSERT_EQ(run(kMavr + " remesh " + in + " -o " + out + " --size-rel 1 --protect-boundaries -q").status, 0);
    const auto verdict = meshcheck("compare " + in + " " + out);
    EXPECT_TRUE(verdict["topology_preserved"].get<bool>());
    // Interfaces frozen: the same interface triangles, at the same coordinates
    // (meshcheck's Hausdorff distance cannot show it: it samples random
    // points on both sides, 6.7e-3 of the diagonal between exact copies here).
    EXPECT_EQ(interface_triangles(mavr::read_mesh(out)), interface_triangles(mavr::read_mesh(in)));
}

// ---- info agrees with meshcheck ---------------------------------------------

TEST(InfoCli, ReportAgreesWithMeshcheck) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    for (const char* name : {"cgal_sphere.mesh", "ircad_tets_labled.mesh"}) {
        const std::string in = (kShared / "data/meshes" / name).string();
        const std::string json = (dir / "report.json").string();
        ASSERT_EQ(run(kMavr + " info " + in + " --report " + json + " --svg " + (dir / "r.svg").string()).status, 0);
        const auto ours = nlohmann::json::parse(slurp(json));
        const auto theirs = meshcheck("stats " + in);
        EXPECT_EQ(ours["signature"], theirs["signature"]) << name;
        EXPECT_EQ(ours["tets"], theirs["tets"]) << name;
        EXPECT_EQ(ours["dihedral_hist_deg"], theirs["dihedral_hist_deg"]) << name;
        EXPECT_NEAR(ours["dihedral_min"].get<double>(), theirs["dihedral_min"].get<double>(), 1e-9) << name;
        EXPECT_TRUE(fs::file_size(dir / "r.svg") > 100);
    }
}

// ---- convert: the naive image mesh as meshcheck sees it ----------------------

TEST(ConvertCli, NaiveImageMeshesHaveTheImagesTopology) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    for (const auto& entry : fs::directory_iterator(kShared / "data/images")) {
        const fs::path in = entry.path();
        if (!mavr::is_image_path(in)) continue;
        const mavr::LabelImage image = mavr::read_label_image(in);
        if (image.values.size() > 2'000'000) continue;  // liver_crop (13M voxels): unit tests check it
        const fs::path out = dir / "naive.mesh";
        ASSERT_EQ(run(kMavr + " convert " + in.string() + " " + out.string()).status, 0) << in;
        const auto stats = meshcheck("stats " + out.string());
        ASSERT_TRUE(stats.is_object()) << in;
        EXPECT_EQ(stats["inverted_or_flat"].get<int>(), 0) << in;
        EXPECT_EQ(stats["signature"]["nonmanifold_faces"].get<int>(), 0) << in;
        // tets per label = 5 x voxels per label
        std::map<int, long> voxels;
        for (auto v : image.values)
            if (v != 0) ++voxels[v];
        for (const auto& [label, count] : voxels)
            EXPECT_EQ(stats["tets_per_label"][std::to_string(label)].get<long>(), 5 * count) << in << " label " << label;
    }
}

// ---- errors ------------------------------------------------------------------

TEST(Errors, UnreadableAndMalformedInputsNameTheFileAndLeaveNoOutput) {
    const fs::path dir = temp_dir();
    const fs::path bad = dir / "bad.mesh";
    std::ofstream(bad) << "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n1 1\n";
    const fs::path out = dir / "never.mesh";
    for (const std::string cmd : {kMavr + " info " + (dir / "missing.mesh").string(),
                                  kMavr + " convert " + bad.string() + " " + out.string(),
                                  kMavr + " remesh " + bad.string() + " -o " + out.string() + " --size 1"}) {
        const CommandResult r = run(cmd);
        EXPECT_NE(r.status, 0) << cmd;
        EXPECT_NE(r.out.find("mavr: error:"), std::string::npos) << r.out;
        EXPECT_TRUE(r.out.find("bad.mesh") != std::string::npos || r.out.find("missing.mesh") != std::string::npos)
            << r.out;
    }
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().extension() == ".tmp", false) << e.path();
}

TEST(Errors, UnwritableOutputsAreRefusedBeforeTheWork) {
    // An output (mesh, report, picture) in a folder that does not exist is
    // refused at once, naming it: the remesh does not run first.
    const std::string in = std::string(MAVR_FIXTURES_DIR) + "/../../examples/sphere.mesh";
    const fs::path dir = temp_dir();
    const std::string nowhere = (dir / "no_such_folder").string();
    const std::string ok = (dir / "out.mesh").string();
    for (const std::string args : {"remesh " + in + " -o " + nowhere + "/x.mesh --size 0.2",
                                   "remesh " + in + " -o " + ok + " --size 0.2 --report " + nowhere + "/r.json",
                                   "remesh " + in + " -o " + ok + " --size 0.2 --svg " + nowhere + "/r.svg",
                                   "remesh " + in + " -o " + dir.string() + " --size 0.2",
                                   "convert " + in + " " + nowhere + "/x.vtu",
                                   "info " + in + " --report " + nowhere + "/r.json"}) {
        const CommandResult r = run(kMavr + " " + args);
        EXPECT_NE(r.status, 0) << args;
        EXPECT_NE(r.out.find("mavr: error:"), std::string::npos) << args << "\n" << r.out;
        EXPECT_EQ(r.out.find("preprocess:"), std::string::npos) << args << "\n" << r.out;  // nothing was remeshed
    }
    EXPECT_FALSE(fs::exists(ok));
    EXPECT_FALSE(fs::exists(nowhere));
}

TEST(Errors, WrongOptionsAreRejected) {
    const std::string in = std::string(MAVR_FIXTURES_DIR) + "/../../examples/sphere.mesh";
    for (const std::string args : {"remesh " + in + " -o x.mesh", "remesh " + in + " -o x.mesh --size -1",
                                   "remesh " + in + " -o x.mesh --size 1 --size-rel 1",
                                   "remesh " + in + " -o x.mesh --size 1 --projection magic",
                                   "remesh " + in + " -o x.unknown --size 1", std::string("frobnicate")}) {
        const CommandResult r = run(kMavr + " " + args);
        EXPECT_NE(r.status, 0) << args << "\n" << r.out;
    }
    // the message names the option and the value or the rule, and no output is left
    const fs::path dir = temp_dir();
    const std::string out = (dir / "never.mesh").string();
    const std::pair<std::string, std::string> cases[] = {
        {"--size 1 --iterations -1", "--iterations: Value -1 not in range 0 to 1000"},
        {"--size 1 --cycles 100000000", "not in range 0 to 1000"},
        {"--size 1 --min-crease-length -2", "--min-crease-length: must be a number >= 0 (got -2)"},
        {"--size 1 --vsa-proxies 0", "--vsa-proxies: must be a positive number (got 0)"},
        {"--size-boundary 0 --size-volume 1", "--size-boundary: must be a positive number (got 0)"},
        {"--size-boundary-rel 1 --size-volume-rel nan", "--size-volume-rel: must be a positive number (got nan)"},
        {"--size 1e-9", "the target edge length 1e-09 asks for about"},
        {"--size-boundary 1e-9 --size-volume 1e-8", "choose a larger size"},
    };
    for (const auto& [args, message] : cases) {
        const CommandResult r = run(kMavr + " remesh " + in + " -o " + out + " " + args);
        EXPECT_EQ(r.status, 1) << args;  // option errors as every other error
        EXPECT_NE(r.out.find("mavr: error: "), std::string::npos) << args << "\n" << r.out;
        EXPECT_NE(r.out.find(message), std::string::npos) << args << "\n" << r.out;
        EXPECT_FALSE(fs::exists(out)) << args;
    }
    // a sequence whose last size is impossible writes no step
    {
        const CommandResult r = run(kMavr + " remesh " + in + " -o " + out + " --size-rel 2,1,1e-7");
        EXPECT_NE(r.status, 0);
        EXPECT_NE(r.out.find("choose a larger size"), std::string::npos) << r.out;
        for (int k = 1; k <= 3; ++k) EXPECT_FALSE(fs::exists(dir / ("never.step" + std::to_string(k) + ".mesh"))) << k;
    }
    // a mesh whose only tet is flat has nothing to remesh
    const fs::path flat = dir / "flat.mesh";
    std::ofstream(flat) << "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n2 0 0 0\n0 0 1 0\n"
                           "Tetrahedra\n1\n1 2 3 4 1\nEnd\n";
    const CommandResult f = run(kMavr + " remesh " + flat.string() + " -o " + out + " --size 0.5");
    EXPECT_NE(f.status, 0);
    EXPECT_NE(f.out.find("no volume"), std::string::npos) << f.out;
    EXPECT_FALSE(fs::exists(out));
    const CommandResult info = run(kMavr + " info " + in + " --target inf");
    EXPECT_NE(info.status, 0);
    EXPECT_NE(info.out.find("--target: must be a positive number (got inf)"), std::string::npos) << info.out;
}

TEST(RemeshCli, LabelsOptionLeavesTheOtherMaterialsUntouched) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const fs::path in = kShared / "data/meshes/cleaver_spheres.mesh", out = dir / "only2.mesh";
    ASSERT_EQ(run(kMavr + " remesh " + in.string() + " -o " + out.string() + " --size-rel 1 --labels 2 -q").status, 0);
    // each tet as its sorted corner coordinates, per label
    auto tets_of = [](const mavr::MeshData& m, mavr::Label label) {
        std::vector<std::array<std::array<double, 3>, 4>> tets;
        for (std::size_t t = 0; t < m.tets.size(); ++t) {
            if (m.tet_labels[t] != label) continue;
            std::array<std::array<double, 3>, 4> c;
            for (int k = 0; k < 4; ++k) {
                const auto& p = m.points[m.tets[t][k]];
                c[k] = {p.x(), p.y(), p.z()};
            }
            std::sort(c.begin(), c.end());
            tets.push_back(c);
        }
        std::sort(tets.begin(), tets.end());
        return tets;
    };
    const mavr::MeshData a = mavr::read_mesh(in), b = mavr::read_mesh(out);
    for (mavr::Label l : {1, 3, 4}) EXPECT_EQ(tets_of(a, l), tets_of(b, l)) << "label " << l;
    EXPECT_NE(tets_of(a, 2), tets_of(b, 2));
    EXPECT_TRUE(meshcheck("compare " + in.string() + " " + out.string())["topology_preserved"].get<bool>());
}

// ---- sizing fields and sessions (issue 4) ---------------------------------------

namespace {
int count_of(const std::string& text, const std::string& part) {
    int n = 0;
    for (auto k = text.find(part); k != std::string::npos; k = text.find(part, k + 1)) ++n;
    return n;
}
}  // namespace

TEST(SizingCli, SessionKeepsTheOriginalsTopologyAtEveryStep) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const fs::path in = kShared / "data/meshes/cleaver_spheres.mesh", out = dir / "session.mesh";
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + out.string() + " --size-rel 4,2,1");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(count_of(r.out, "mavr: topology: equal to the input's"), 3) << r.out;
    for (int k = 1; k <= 3; ++k) {
        const fs::path step = dir / ("session.step" + std::to_string(k) + ".mesh");
        ASSERT_TRUE(fs::exists(step)) << step;
        const auto verdict = meshcheck("compare " + in.string() + " " + step.string());
        EXPECT_TRUE(verdict["topology_preserved"].get<bool>()) << "step " << k << " "
                                                               << verdict["signature_differences"].dump();
        // The tip of the 1-2-3 curve at (14, 14, 14), which the coarse first
        // step cuts, is back at the last (4.6e-2 of the diagonal when no
        // split or smoothing went back onto the input curve's sharp turns,
        // 2.6e-2 with them), and the details the steps got back are not cut
        // again by their collapses (DeviationBounds::collapse_input kept in
        // session steps: 2.95e-2 -> 2.19e-2; the direct run at 1: 1.78e-2).
        if (k == 3) EXPECT_LT(verdict["hausdorff_rel_max"].get<double>(), 2.6e-2);
    }
    // one more step by hand from the last output, with the original as reference
    const fs::path again = dir / "again.mesh";
    const CommandResult r2 = run(kMavr + " remesh " + (dir / "session.step3.mesh").string() + " -o " + again.string() +
                                 " --size-rel 1.5 --reference " + in.string());
    ASSERT_EQ(r2.status, 0) << r2.out;
    EXPECT_EQ(count_of(r2.out, "mavr: topology: equal to the reference's"), 1) << r2.out;
    EXPECT_TRUE(meshcheck("compare " + in.string() + " " + again.string())["topology_preserved"].get<bool>());
}

// A session step from a previous output runs without an imaginary layer, so
// the box of a label image is one outer interface, not a region per face as
// in the direct run: its PSS fit must still keep each face apart at the box's
// edges (MlsOptions::pss_creases), or the last step rounds them (0.057 off
// the planes at 2 voxels before).
TEST(SizingCli, SessionKeepsAnImagesBoxFacesFlat) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const fs::path in = kShared / "data/images/quadDomainCube.inr", out = dir / "box.mesh";
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + out.string() + " --size-rel 8,4,2 -q");
    ASSERT_EQ(r.status, 0) << r.out;
    const mavr::MeshData mesh = mavr::read_mesh(dir / "box.step3.mesh");
    mavr::Vec3 lo = mesh.points.front(), hi = lo;
    for (const auto& p : mesh.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::set<std::array<double, 3>> outer;  // the corners of the faces with the outside (label 0)
    for (const auto& t : interface_triangles(mesh))
        if (t[9] == 0)
            for (int k = 0; k < 3; ++k) outer.insert({t[3 * k], t[3 * k + 1], t[3 * k + 2]});
    ASSERT_GT(outer.size(), 100u);
    std::size_t off = 0;
    double worst = 0.0;
    for (const auto& c : outer) {
        const mavr::Vec3 p(c[0], c[1], c[2]);
        const double d = std::min((p - lo).cwiseAbs().minCoeff(), (hi - p).cwiseAbs().minCoeff());
        worst = std::max(worst, d);
        if (d > 1e-9 * (hi - lo).norm()) ++off;
    }
    EXPECT_EQ(off, 0u) << "of " << outer.size() << " outer boundary vertices, up to " << worst << " off the box";
}

TEST(SizingCli, GradedMeshHasFewerTetsAndReportsTheLocalTarget) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const fs::path in = kShared / "data/meshes/cgal_sphere.mesh";
    const fs::path uniform = dir / "uniform.mesh", graded = dir / "graded.mesh", rep = dir / "graded.json";
    ASSERT_EQ(run(kMavr + " remesh " + in.string() + " -o " + uniform.string() + " --size-rel 1 -q").status, 0);
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + graded.string() +
                                " --size-boundary-rel 1 --size-volume-rel 8 --gradation 1.5 --report " + rep.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("of the local target"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("distance field"), std::string::npos) << r.out;
    EXPECT_LT(mavr::read_mesh(graded).tets.size(), mavr::read_mesh(uniform).tets.size() / 2);
    std::ifstream f(rep);
    const auto report = nlohmann::json::parse(f);
    EXPECT_TRUE(report.contains("edges_within_4/5_4/3_of_local_target")) << report.dump();
    // the remesher's own record: one entry per phase, and every collapse attempt of the
    // iterations and cycles by outcome (sliver removal's collapses are its own)
    ASSERT_TRUE(report.contains("remesh"));
    const auto& run_record = report["remesh"];
    EXPECT_FALSE(run_record["phases"].empty());
    std::size_t done = 0, collapses = 0;
    for (const auto& p : run_record["phases"])
        if (p["phase"] == "iteration" || p["phase"] == "cycle") collapses += p["collapses"].get<std::size_t>();
    if (run_record["collapse_attempts"].contains("none")) done = run_record["collapse_attempts"]["none"].get<std::size_t>();
    EXPECT_EQ(done, collapses);
    EXPECT_TRUE(meshcheck("compare " + in.string() + " " + graded.string())["topology_preserved"].get<bool>());
}

// Issue 3: the tets left under --min-angle are reported, counted as the
// referee counts them, with the places they are in.
TEST(RemeshCli, ReportsTheTetsLeftUnderTheMinimumAngle) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const fs::path in = kShared / "data/meshes/ircad_tets_labled.mesh";
    const fs::path out = dir / "out.mesh", rep = dir / "out.json";
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + out.string() +
                                " --size-rel 1 --min-angle 20 --report " + rep.string());
    ASSERT_EQ(r.status, 0) << r.out;
    std::ifstream f(rep);
    const auto q = nlohmann::json::parse(f)["remesh"]["low_quality"];
    const auto stats = meshcheck("stats " + out.string());
    ASSERT_TRUE(stats.is_object());
    EXPECT_EQ(q["threshold_deg"].get<double>(), 20.0);
    EXPECT_EQ(q["tets"].get<std::size_t>(), stats["tets_min_dihedral_below"]["20"].get<std::size_t>()) << q.dump();
    EXPECT_LE(q["on_features"].get<std::size_t>(), q["tets"].get<std::size_t>());
    std::size_t in_places = 0;
    double previous = 0.0;
    for (const auto& p : q["worst_places"]) {
        in_places += p["tets"].get<std::size_t>();
        EXPECT_GE(p["min_dihedral"].get<double>(), previous) << "worst first";
        previous = p["min_dihedral"].get<double>();
    }
    if (q["places"].get<std::size_t>() <= q["worst_places"].size()) EXPECT_EQ(in_places, q["tets"].get<std::size_t>());
    EXPECT_NE(r.out.find("quality: "), std::string::npos) << r.out;
}

TEST(SizingCli, BadSizingInputsAreClearErrors) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    const std::string in = (kShared / "data/meshes/cleaver_spheres.mesh").string();
    const std::string out = (dir / "never.mesh").string();
    std::ofstream(dir / "neg.sol") << "MeshVersionFormatted 2\nDimension 3\nSolAtVertices\n1\n1 1\n-2\nEnd\n";
    const std::pair<std::string, std::string> cases[] = {
        {"--size 1 --label-size 9=1", "label 9 is not a material"},
        {"--size 1 --label-size 2=-0.5", "-0.5"},
        {"--size 1 --label-size 2=0", "positive"},
        {"--size 1 --size-region sphere:0,0,0,1=nan", "nan"},
        {"--size-boundary 1", "--size-volume"},
        {"--size 1 --gradation 0.2", "--gradation"},
        {"--size 1 --sizing-image " + (dir / "missing.inr").string(), "missing.inr"},
        {"--size 1 --sizing-sol " + in + " " + (dir / "neg.sol").string(), "neg.sol"},
        {"--size 1 --reference " + (dir / "nothere.mesh").string(), "nothere.mesh"},
        {"--size 1,2 -o " + out + ",b.mesh,c.mesh", "3 output names for 2 steps"},
    };
    for (const auto& [args, part] : cases) {
        const bool own_output = args.find(" -o ") != std::string::npos;
        const CommandResult r = run(kMavr + " remesh " + in + (own_output ? "" : " -o " + out) + " " + args);
        EXPECT_EQ(r.status, 1) << args << "\n" << r.out;
        EXPECT_NE(r.out.find("mavr: error:"), std::string::npos) << args << "\n" << r.out;
        EXPECT_NE(r.out.find(part), std::string::npos) << args << "\n" << r.out;
    }
    EXPECT_FALSE(fs::exists(out));
}

// ---- clean-up (issue 6) --------------------------------------------------------

namespace {

/// Remeshes `in` with the clean-up `options`, writes the cleaned input with
/// `mavr convert` and the same absolute bound (read back from the report), and
/// referees: the output keeps the cleaned input's topology, no inverted tets.
void check_cleanup_remesh(const fs::path& in, const std::string& size, const std::string& options,
                          const std::string& convert_options) {
    const fs::path dir = temp_dir();
    const std::string stem = fs::path(in).stem().stem().string();
    const fs::path out = dir / (stem + "_clean_out.mesh"), cleaned = dir / (stem + "_cleaned.mesh"),
                   json = dir / (stem + "_clean.json");
    const CommandResult r = run(kMavr + " remesh " + in.string() + " -o " + out.string() + " " + size + " " + options +
                                " --report " + json.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("mavr: clean-up"), std::string::npos) << r.out;  // the summary on stderr (not with -q)
    const auto report = nlohmann::json::parse(slurp(json));
    ASSERT_TRUE(report.contains("cleanup"));
    const auto& cleanup = report["cleanup"];
    EXPECT_GT(cleanup["components_merged"].get<int>() + static_cast<int>(cleanup["relabelled_voxels"].size()), 0);
    const std::string bound = cleanup["min_component_volume"].dump();
    ASSERT_EQ(run(kMavr + " convert " + in.string() + " " + cleaned.string() + " --min-component-volume " + bound +
                  " " + convert_options)
                  .status,
              0);
    // the report's "after" signature is the cleaned input's, as meshcheck sees it
    const auto stats = meshcheck("stats " + cleaned.string());
    ASSERT_TRUE(stats.is_object());
    EXPECT_EQ(cleanup["signature_after"], stats["signature"]);
    const auto verdict = meshcheck("compare " + cleaned.string() + " " + out.string());
    ASSERT_TRUE(verdict.is_object());
    EXPECT_TRUE(verdict["topology_preserved"].get<bool>()) << verdict["signature_differences"].dump();
    EXPECT_EQ(verdict["output"]["inverted_or_flat"].get<int>(), 0);
}

}  // namespace

TEST(CleanupCli, RemeshedMeshKeepsTheCleanedInputsTopology) {
    REQUIRE_SHARED();
    check_cleanup_remesh(kShared / "data/meshes/ircad_tets_labled.mesh", "--size-rel 1", "--min-component-size 1",
                         "");
}

TEST(CleanupCli, RemeshedImageKeepsTheCleanedImagesTopology) {
    REQUIRE_SHARED();
    check_cleanup_remesh(kShared / "data/images/cleaver_spheres_argmax.inr.gz", "--size 2",
                         "--min-component-size 1 --fix-diagonal-contacts", "--fix-diagonal-contacts");
}

TEST(CleanupCli, WithoutEffectTheOutputIsTheSameBytes) {
    REQUIRE_SHARED();
    const fs::path dir = temp_dir();
    for (const char* name : {"meshes/cleaver_spheres.mesh", "images/cleaver_spheres_argmax.inr.gz"}) {
        const std::string in = (kShared / "data" / name).string();
        const std::string a = (dir / "plain.mesh").string(), b = (dir / "bound0.mesh").string(),
                          c = (dir / "tiny.mesh").string();
        ASSERT_EQ(run(kMavr + " convert " + in + " " + a).status, 0);
        const CommandResult r0 = run(kMavr + " convert " + in + " " + b + " --min-component-volume 0");
        ASSERT_EQ(r0.status, 0) << r0.out;
        EXPECT_NE(r0.out.find("signature unchanged"), std::string::npos) << r0.out;
        ASSERT_EQ(run(kMavr + " convert " + in + " " + c + " --min-component-volume 1e-30").status, 0);
        EXPECT_EQ(slurp(a), slurp(b)) << name;
        EXPECT_EQ(slurp(a), slurp(c)) << name;
    }
}

TEST(CleanupCli, BadCleanupOptionsAreErrors) {
    const std::string in = std::string(MAVR_FIXTURES_DIR) + "/../../examples/sphere.mesh";
    for (const std::string args : {"remesh " + in + " -o x.mesh --size 1 --min-component-volume -1",
                                   "remesh " + in + " -o x.mesh --size 1 --min-component-size -0.5",
                                   "remesh " + in + " -o x.mesh --size 1 --fix-diagonal-contacts",
                                   "convert " + in + " x.mesh --min-component-volume -1"}) {
        const CommandResult r = run(kMavr + " " + args);
        EXPECT_NE(r.status, 0) << args;
        EXPECT_NE(r.out.find("mavr: error:"), std::string::npos) << args << "\n" << r.out;
    }
    const CommandResult r = run(kMavr + " remesh " + in + " -o x.mesh --size 1 --min-component-volume -1");
    EXPECT_NE(r.out.find("-1"), std::string::npos) << r.out;
    EXPECT_NE(run(kMavr + " convert " + in + " x.mesh --min-component-size 1").status, 0);  // no target in convert
    EXPECT_FALSE(fs::exists("x.mesh"));
}
