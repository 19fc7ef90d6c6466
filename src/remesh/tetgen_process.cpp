#include "remesh/tetgen_process.hpp"

#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <vector>

namespace mavr::tetgen_process {

namespace {

struct Job {
    const std::string* switches;
    tetgenio* in;
    int result_fd;
    int status = kUnknownThrow;
};

/// The child's terminate handler: reached, without unwinding, when TetGen throws.
[[noreturn]] void exit_with_tetgen_code() {
    int status = kUnknownThrow;
    if (std::current_exception()) {
        try {
            throw;
        } catch (int code) {
            if (code > 0 && code < 100) status = kTetgenCode + code;
        } catch (...) {
        }
    }
    std::fflush(stdout);
    ::_exit(status);
}

void* tetgen_thread(void* arg) {
    auto& job = *static_cast<Job*>(arg);
    tetgenio out;
    std::string switches = *job.switches;  // (tetrahedralize takes a mutable string)
    tetrahedralize(switches.data(), job.in, &out);
    job.status = write_result(job.result_fd, out) ? 0 : kWriteFailed;
    return nullptr;
}

constexpr std::uint64_t kJobMagic = 0x6d6176722d746731;  // "mavr-tg1"

}  // namespace

bool write_all(int fd, const void* data, std::size_t bytes) {
    const auto* p = static_cast<const char*>(data);
    while (bytes > 0) {
        const auto n = ::write(fd, p, bytes);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        p += n;
        bytes -= static_cast<std::size_t>(n);
    }
    return true;
}

bool read_all(int fd, void* data, std::size_t bytes) {
    auto* p = static_cast<char*>(data);
    while (bytes > 0) {
        const auto n = ::read(fd, p, bytes);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        p += n;
        bytes -= static_cast<std::size_t>(n);
    }
    return true;
}

bool write_result(int fd, const tetgenio& out) {
    const std::array<std::int64_t, 4> sizes{out.numberofpoints, out.numberoftetrahedra,
                                            out.neighborlist ? out.numberoftetrahedra : 0, out.numberoftrifaces};
    return write_all(fd, sizes.data(), sizeof sizes) &&
           write_all(fd, out.pointlist, sizeof(double) * 3 * static_cast<std::size_t>(sizes[0])) &&
           write_all(fd, out.tetrahedronlist, sizeof(int) * 4 * static_cast<std::size_t>(sizes[1])) &&
           write_all(fd, out.neighborlist, sizeof(int) * 4 * static_cast<std::size_t>(sizes[2]));
}

std::optional<Result> read_result(int fd) {
    std::array<std::int64_t, 4> sizes{};
    if (::lseek(fd, 0, SEEK_SET) != 0 || !read_all(fd, sizes.data(), sizeof sizes)) return std::nullopt;
    if (std::any_of(sizes.begin(), sizes.end(), [](std::int64_t n) { return n < 0; })) return std::nullopt;
    Result m;
    m.num_trifaces = static_cast<std::size_t>(sizes[3]);
    std::vector<double> xyz(3 * static_cast<std::size_t>(sizes[0]));
    std::vector<int> tets(4 * static_cast<std::size_t>(sizes[1])), neighbors(4 * static_cast<std::size_t>(sizes[2]));
    if (!read_all(fd, xyz.data(), sizeof(double) * xyz.size()) || !read_all(fd, tets.data(), sizeof(int) * tets.size()) ||
        !read_all(fd, neighbors.data(), sizeof(int) * neighbors.size()))
        return std::nullopt;
    for (std::size_t i = 0; i < xyz.size(); i += 3) m.points.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
    for (std::size_t i = 0; i < tets.size(); i += 4) {
        std::array<std::uint32_t, 4> t{};
        for (int k = 0; k < 4; ++k) {
            if (tets[i + k] < 0 || tets[i + k] >= sizes[0]) return std::nullopt;
            t[k] = static_cast<std::uint32_t>(tets[i + k]);
        }
        m.tets.push_back(t);
    }
    for (std::size_t i = 0; i < neighbors.size(); i += 4)
        m.neighbors.push_back({neighbors[i], neighbors[i + 1], neighbors[i + 2], neighbors[i + 3]});
    return m;
}

void set_triangle(tetgenio::facet& f, int a, int b, int c) {
    tetgenio::init(&f);
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    tetgenio::polygon& p = f.polygonlist[0];
    tetgenio::init(&p);
    p.numberofvertices = 3;
    p.vertexlist = new int[3]{a, b, c};
}

bool write_job(int fd, const std::string& switches, const tetgenio& in) {
    std::vector<int> triangles;
    triangles.reserve(3 * static_cast<std::size_t>(in.numberoffacets));
    for (int i = 0; i < in.numberoffacets; ++i) {
        const tetgenio::facet& f = in.facetlist[i];
        if (f.numberofpolygons != 1 || f.polygonlist[0].numberofvertices != 3) return false;
        triangles.insert(triangles.end(), f.polygonlist[0].vertexlist, f.polygonlist[0].vertexlist + 3);
    }
    const std::array<std::int64_t, 6> header{static_cast<std::int64_t>(kJobMagic),
                                             static_cast<std::int64_t>(switches.size()),
                                             in.numberofpoints,
                                             in.numberoffacets,
                                             in.numberofholes,
                                             in.firstnumber};
    return write_all(fd, header.data(), sizeof header) && write_all(fd, switches.data(), switches.size()) &&
           write_all(fd, in.pointlist, sizeof(double) * 3 * static_cast<std::size_t>(in.numberofpoints)) &&
           write_all(fd, triangles.data(), sizeof(int) * triangles.size()) &&
           write_all(fd, in.holelist, sizeof(double) * 3 * static_cast<std::size_t>(in.numberofholes));
}

bool read_job(int fd, std::string& switches, tetgenio& in) {
    std::array<std::int64_t, 6> header{};
    if (::lseek(fd, 0, SEEK_SET) != 0 || !read_all(fd, header.data(), sizeof header)) return false;
    const auto [magic, length, points, facets, holes, first] = header;
    constexpr std::int64_t kMax = std::int64_t{1} << 31;
    if (magic != static_cast<std::int64_t>(kJobMagic) || length < 0 || length > 64 || points < 0 || points >= kMax ||
        facets < 0 || facets >= kMax || holes < 0 || holes >= kMax)
        return false;
    switches.resize(static_cast<std::size_t>(length));
    if (!read_all(fd, switches.data(), switches.size())) return false;
    in.firstnumber = static_cast<int>(first);
    in.numberofpoints = static_cast<int>(points);
    in.pointlist = new double[3 * static_cast<std::size_t>(points)];
    if (!read_all(fd, in.pointlist, sizeof(double) * 3 * static_cast<std::size_t>(points))) return false;
    std::vector<int> triangles(3 * static_cast<std::size_t>(facets));
    if (!read_all(fd, triangles.data(), sizeof(int) * triangles.size())) return false;
    in.numberoffacets = static_cast<int>(facets);
    in.facetlist = facets > 0 ? new tetgenio::facet[static_cast<std::size_t>(facets)] : nullptr;
    for (std::size_t i = 0; i < static_cast<std::size_t>(facets); ++i)
        set_triangle(in.facetlist[i], triangles[3 * i], triangles[3 * i + 1], triangles[3 * i + 2]);
    in.numberofholes = static_cast<int>(holes);
    in.holelist = holes > 0 ? new double[3 * static_cast<std::size_t>(holes)] : nullptr;
    return read_all(fd, in.holelist, sizeof(double) * 3 * static_cast<std::size_t>(holes));
}

void run_and_exit(const std::string& switches, tetgenio& in, int result_fd) {
    std::set_terminate(exit_with_tetgen_code);
    Job job{&switches, &in, result_fd};
    pthread_t thread;
    if (::pthread_create(&thread, nullptr, tetgen_thread, &job) != 0) ::_exit(kNoThread);
    ::pthread_join(thread, nullptr);
    std::fflush(stdout);
    ::_exit(job.status);
}

}  // namespace mavr::tetgen_process
