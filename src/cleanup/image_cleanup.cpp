// Clean-up of a label image before the naive mesh (issue 6): 6-connected
// islands below a volume bound merged by shared face area (a segmentation
// tool's islands filter: 3D Slicer's Islands effect, CGAL Mesh_3's image
// preprocessing; Faraj et al. 2016, section 6, removing isolated voxels), and
// diagonal contacts resolved with the (26, 6) connectivity pair of digital
// topology (Kong and Rosenfeld 1989): materials are connected, the background
// separated. The rule is stated in include/mavr/cleanup.hpp.
//
// Why connect materials: two voxels of one material touching only along an
// edge or at a vertex make the naive mesh non-manifold there (the material is
// two wedges or two cones glued at an edge or a point, with four interface
// sheets and a spurious 1-junction or corner); the remesher must keep that
// feature exactly, at voxel size, and it leaves the worst tets. Connecting
// (one voxel relabelled, two for a vertex) keeps thin diagonal structures such
// as vessels in one piece, which is what the segmentation meant; separating
// a material would cut them. For the background the dual choice (separating
// it, i.e. filling one of its two voxels with the surrounding material) is the
// one that never thins a material.
#include "cleanup/component_merge.hpp"

#include <mavr/cleanup.hpp>

#include <fmt/format.h>

#include <cmath>

namespace mavr {
namespace {

using Index = std::int64_t;

/// Cells = voxels (x fastest); faces = the 6 face neighbours inside the box.
class VoxelDomain {
public:
    explicit VoxelDomain(const LabelImage& image) : dims_(image.dims) {
        const Vec3& s = image.spacing;
        volume_ = s.x() * s.y() * s.z() * std::abs(image.direction.determinant());
        area_ = {s.y() * s.z(), s.x() * s.z(), s.x() * s.y()};
        stride_ = {1, dims_[0], dims_[0] * dims_[1]};
    }
    double volume(std::size_t) const { return volume_; }
    template <class F> void for_each_face(std::size_t c, F f) const {
        Index rest = static_cast<Index>(c);
        const Index ijk[3] = {rest % dims_[0], (rest / dims_[0]) % dims_[1], rest / (dims_[0] * dims_[1])};
        for (int a = 0; a < 3; ++a) {
            if (ijk[a] > 0) f(c - static_cast<std::size_t>(stride_[a]), area_[a]);
            if (ijk[a] + 1 < dims_[a]) f(c + static_cast<std::size_t>(stride_[a]), area_[a]);
        }
    }

private:
    std::array<Index, 3> dims_, stride_;
    std::array<double, 3> area_;
    double volume_ = 0;
};

std::array<Index, 3> voxel_of(const LabelImage& image, Index c) {
    return {c % image.dims[0], (c / image.dims[0]) % image.dims[1], c / (image.dims[0] * image.dims[1])};
}

/// The diagonal-contact sweep: edge contacts over the whole image, then
/// vertex contacts, relabelling in place (later checks see earlier changes).
class ContactFixer {
public:
    /// With a null report, only counts.
    ContactFixer(LabelImage& image, CleanupReport* report, int round) : image_(image), report_(report), round_(round) {
        stride_ = {1, image.dims[0], image.dims[0] * image.dims[1]};
        if (!report_) return;
        Label last = 0;
        std::size_t* slot = nullptr;
        for (Label l : image.values) {
            if (!slot || l != last) slot = &count_[l], last = l;
            ++*slot;
        }
    }

    std::size_t relabelled() const { return relabelled_; }

    /// Returns the number of contacts met (each resolved when fixing).
    std::size_t sweep() {
        std::size_t found = 0;
        const auto& d = image_.dims;
        for (int ax = 0; ax < 3; ++ax) {  // edges parallel to axis ax
            const int u = (ax + 1) % 3, w = (ax + 2) % 3;
            for (Index t = 0; t < d[ax]; ++t)
                for (Index b = 0; b + 1 < d[w]; ++b)
                    for (Index a = 0; a + 1 < d[u]; ++a) {
                        const Index q0 = t * stride_[ax] + a * stride_[u] + b * stride_[w];
                        const std::array<Index, 4> q{q0, q0 + stride_[u], q0 + stride_[u] + stride_[w],
                                                     q0 + stride_[w]};
                        found += edge(q);
                    }
        }
        for (Index k = 0; k + 1 < d[2]; ++k)
            for (Index j = 0; j + 1 < d[1]; ++j)
                for (Index i = 0; i + 1 < d[0]; ++i) found += block(image_.index(i, j, k));
        return found;
    }

private:
    Label at(Index c) const { return image_.values[static_cast<std::size_t>(c)]; }

    /// Face neighbours of voxel c with label l.
    int face_count(Index c, Label l) const {
        int n = 0;
        const auto ijk = voxel_of(image_, c);
        for (int a = 0; a < 3; ++a) {
            if (ijk[a] > 0 && at(c - stride_[a]) == l) ++n;
            if (ijk[a] + 1 < image_.dims[a] && at(c + stride_[a]) == l) ++n;
        }
        return n;
    }

    /// Of two labels, the one whose contact is kept connected.
    Label winner(Label a, Label b) const {
        if ((a > 0) != (b > 0)) return a > 0 ? a : b;
        const std::size_t ca = count(a), cb = count(b);
        if (ca != cb) return ca < cb ? a : b;
        return std::min(a, b);
    }
    std::size_t count(Label l) const {
        const auto it = count_.find(l);
        return it == count_.end() ? 0 : it->second;
    }

    /// The most frequent material among the face neighbours of c (ties: winner()).
    Label surrounding_material(Index c) const {
        std::map<Label, int> n;
        const auto ijk = voxel_of(image_, c);
        for (int a = 0; a < 3; ++a) {
            if (ijk[a] > 0 && at(c - stride_[a]) > 0) ++n[at(c - stride_[a])];
            if (ijk[a] + 1 < image_.dims[a] && at(c + stride_[a]) > 0) ++n[at(c + stride_[a])];
        }
        Label best = kBackground;
        int most = 0;
        for (const auto& [l, k] : n)
            if (k > most || (k == most && winner(l, best) == l)) best = l, most = k;
        return best;
    }

    void relabel(Index c, Label to, Label contact, const char* kind) {
        if (at(c) == to) return;
        report_->relabelled_voxels.push_back({round_, voxel_of(image_, c), at(c), to, contact, kind});
        image_.values[static_cast<std::size_t>(c)] = to;
        ++relabelled_;
    }

    /// Separates a background contact between voxels p0 and p1 (both label 0).
    void separate(Index p0, Index p1, const char* kind) {
        const int b0 = face_count(p0, kBackground), b1 = face_count(p1, kBackground);
        const Index p = b0 != b1 ? (b0 < b1 ? p0 : p1) : std::min(p0, p1);
        const Label to = surrounding_material(p);
        if (to > 0) relabel(p, to, kBackground, kind);
    }

    /// Four voxels around an edge, in cyclic order.
    std::size_t edge(const std::array<Index, 4>& q) {
        const Label l0 = at(q[0]), l1 = at(q[1]), l2 = at(q[2]), l3 = at(q[3]);
        const bool even = l0 == l2 && l1 != l0 && l3 != l0;
        const bool odd = l1 == l3 && l0 != l1 && l2 != l1;
        if (!even && !odd) return 0;
        if (!report_) return 1;
        const bool use_even = even && (!odd || winner(l0, l1) == l0);
        const Label a = use_even ? l0 : l1;
        const Index p0 = use_even ? q[0] : q[1], p1 = use_even ? q[2] : q[3];
        const Index b0 = use_even ? q[1] : q[0], b1 = use_even ? q[3] : q[2];
        if (a > 0) {
            const int n0 = face_count(b0, a), n1 = face_count(b1, a);
            relabel(n0 != n1 ? (n0 > n1 ? b0 : b1) : std::min(b0, b1), a, a, "edge");
        } else {
            separate(p0, p1, "edge");
        }
        return 1;
    }

    /// The 2x2x2 block whose lowest voxel is c0.
    std::size_t block(Index c0) {
        std::array<Index, 8> v{};
        for (int c = 0; c < 8; ++c) v[c] = c0 + (c & 1) * stride_[0] + ((c >> 1) & 1) * stride_[1] + (c >> 2) * stride_[2];
        std::size_t found = 0;
        for (int c = 0; c < 4; ++c) {
            const Label a = at(v[c]);
            if (at(v[c ^ 7]) != a) continue;
            bool alone = true;
            for (int o = 0; o < 8; ++o)
                if (o != c && o != (c ^ 7) && at(v[o]) == a) alone = false;
            if (!alone) continue;
            ++found;
            if (!report_) continue;
            if (a == kBackground) {
                separate(v[c], v[c ^ 7], "vertex");
                continue;
            }
            // Connect along the monotone path (two middle voxels) with most face neighbours of label a.
            static constexpr int kAxes[6][2] = {{1, 2}, {1, 4}, {2, 1}, {2, 4}, {4, 1}, {4, 2}};
            int best = -1, best_score = -1;
            for (int p = 0; p < 6; ++p) {
                const int m1 = c ^ kAxes[p][0], m2 = m1 ^ kAxes[p][1];
                const int score = face_count(v[m1], a) + face_count(v[m2], a);
                if (score > best_score) best = p, best_score = score;
            }
            const int m1 = c ^ kAxes[best][0], m2 = m1 ^ kAxes[best][1];
            relabel(v[m1], a, a, "vertex");
            relabel(v[m2], a, a, "vertex");
        }
        return found;
    }

    LabelImage& image_;
    CleanupReport* report_;
    int round_;
    std::size_t relabelled_ = 0;
    std::array<Index, 3> stride_{};
    std::map<Label, std::size_t> count_;
};

void check_image(const LabelImage& image) {
    const auto& d = image.dims;
    if (d[0] < 1 || d[1] < 1 || d[2] < 1 ||
        image.values.size() != static_cast<std::size_t>(d[0]) * static_cast<std::size_t>(d[1]) * static_cast<std::size_t>(d[2]))
        throw Error(fmt::format("clean-up: image of {}x{}x{} voxels holds {} values", d[0], d[1], d[2],
                                image.values.size()));
    for (Label l : image.values)
        if (l < 0) throw Error(fmt::format("clean-up: negative voxel label {} (map the labels first)", l));
}

}  // namespace

LabelImage map_image_labels(const LabelImage& image, const NaiveMeshOptions& options) {
    LabelImage out = image;
    std::map<Label, Label> cache;
    for (Label& value : out.values) {
        auto [it, fresh] = cache.try_emplace(value, value);
        if (fresh) {
            Label l = value;
            if (auto r = options.relabel.find(value); r != options.relabel.end()) l = r->second;
            if (l == options.background || std::find(options.drop.begin(), options.drop.end(), l) != options.drop.end())
                l = kBackground;
            it->second = l;
        }
        value = it->second;
    }
    return out;
}

std::size_t count_diagonal_contacts(const LabelImage& image) {
    LabelImage copy = image;  // a counting sweep (no report) writes nothing, but the fixer holds a mutable image
    return ContactFixer(copy, nullptr, 0).sweep();
}

CleanupReport clean_label_image(LabelImage& image, const CleanupOptions& options) {
    const double bound = options.min_component_volume;
    if (!(bound >= 0) || !std::isfinite(bound))
        throw Error(fmt::format("clean-up: the minimum component volume must be a finite number >= 0 (got {})", bound));
    check_image(image);
    CleanupReport report;
    report.domain = "voxels";
    report.min_component_volume = bound;
    report.fix_diagonal_contacts = options.fix_diagonal_contacts;
    const VoxelDomain domain(image);
    constexpr int kMaxRounds = 16;
    for (int round = 1; round <= kMaxRounds; ++round) {
        bool changed = false;
        if (bound > 0) {
            auto merged = cleanup::merge_small_components(domain, image.values, {.bound = bound});
            for (auto& change : merged.changes) {
                change.round = round;
                change.first_voxel = voxel_of(image, static_cast<Index>(change.first_element));
                report.merged.push_back(change);
            }
            changed = !merged.changes.empty();
        }
        if (options.fix_diagonal_contacts) {
            ContactFixer fixer(image, &report, round);
            const std::size_t found = fixer.sweep();
            report.diagonal_contacts_found += found;
            changed = changed || fixer.relabelled() > 0;
        }
        if (!changed) break;
    }
    if (options.fix_diagonal_contacts) report.diagonal_contacts_remaining = count_diagonal_contacts(image);
    return report;
}

}  // namespace mavr
