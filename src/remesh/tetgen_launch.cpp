// The parent side of remesh/tetgen_process.hpp: starting TetGen's child
// process and reading its result back.
//
// tetgen_process.hpp says why TetGen runs in a child process and how
// the child side works. Whatever TetGen does (fail, crash, print), the
// caller's process is untouched and its stdout silent; the result comes back
// through a temporary file, TetGen's messages through another. The forked
// child execs the mavr-tetgen worker when it finds it (next to the running
// program, else where the build put it), else runs TetGen itself; it calls
// only TetGen, malloc and stdio, which glibc keeps usable after fork() even
// when the caller has other threads.

#include "remesh/tetgen_process.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace mavr::tetgen_process {

namespace {

std::string tetgen_code_meaning(int code) {
    switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error";
    case 3: return "a self-intersection was detected";
    case 4: return "a very small input feature size was detected";
    case 5: return "two very close input facets were detected";
    case 10: return "an input error was detected";
    default: return fmt::format("error code {}", code);
    }
}

/// The first line of TetGen's messages that says something, if any.
std::string first_message_line(std::FILE* file) {
    std::rewind(file);
    char line[512];
    while (std::fgets(line, sizeof line, file)) {
        std::string s(line);
        const auto first = s.find_first_not_of(" \t\r\n");
        if (first == std::string::npos) continue;
        const auto last = s.find_last_not_of(" \t\r\n");
        return s.substr(first, last - first + 1);
    }
    return {};
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using TempFile = std::unique_ptr<std::FILE, FileCloser>;

/// The mavr-tetgen worker: next to the running program (an installed or
/// built mavr), else where this build put it (MAVR_TETGEN_WORKER: the tests'
/// programs); empty when neither is there.
const std::string& tetgen_worker() {
    static const std::string path = [] {
        std::error_code ec;
        const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
        if (!ec) {
            const std::filesystem::path next = self.parent_path() / "mavr-tetgen";
            if (::access(next.c_str(), X_OK) == 0) return next.string();
        }
#ifdef MAVR_TETGEN_WORKER
        if (::access(MAVR_TETGEN_WORKER, X_OK) == 0) return std::string(MAVR_TETGEN_WORKER);
#endif
        return std::string();
    }();
    return path;
}

enum class TetgenChild { Worker, Forked };

/// The worker takes PLCs of at least this many facets. Starting it costs
/// about 5 ms (loading TetGen and the C++ runtime: cgal_sphere at 2x, two
/// calls, 0.135 -> 0.155 s); a forked child costs nothing to start, but its
/// resident set is the caller's plus TetGen's, which matters where both are
/// large: hand.mesh's layer (10.3k facets) peaks at 30.9 MB forked, 27.9 MB in
/// the worker (CGAL's hand 2x: 29.8); the benchmark's other layers have 1.0k -
/// 4.6k facets and stay under 17 MB either way.
constexpr int kWorkerMinFacets = 8192;

/// Runs tetrahedralize(switches, in) in a child process: the mavr-tetgen
/// worker for a large PLC when there is one (the job written to a third
/// temporary file), else the forked child itself; also the forked child when
/// the worker cannot read the job (another build's worker).
std::variant<Result, Failure> run_child(const std::string& switches, tetgenio& in, TetgenChild child) {
    const TempFile result(std::tmpfile()), chatter(std::tmpfile());
    if (!result || !chatter) return Failure{0, "no temporary file for TetGen's output"};
    // The worker's arguments, made before the fork (the child only execs).
    TempFile job;
    std::string job_arg, result_arg;
    if (const std::string& worker = tetgen_worker();
        child == TetgenChild::Worker && in.numberoffacets >= kWorkerMinFacets && !worker.empty()) {
        job.reset(std::tmpfile());
        if (job && write_job(::fileno(job.get()), switches, in)) {
            job_arg = std::to_string(::fileno(job.get()));
            result_arg = std::to_string(::fileno(result.get()));
        } else {
            job.reset();
        }
    }
    std::fflush(nullptr);  // nothing buffered may be written twice
    // Without the worker, the child's resident set starts as the caller's:
    // the free pages of the heap are given back first, so they are not
    // counted twice (TetGen's pools come on top, hand.mesh's layer 20.7 MB:
    // subfaces 7.1, the flip queue 5.7, tets 3.9; hand at 2x 33.1 -> 30.9 MB).
    if (!job) ::malloc_trim(0);
    const pid_t pid = ::fork();
    if (pid < 0) return Failure{0, fmt::format("cannot start TetGen: {}", std::strerror(errno))};
    if (pid == 0) {
        ::dup2(::fileno(chatter.get()), STDOUT_FILENO);
        ::dup2(::fileno(chatter.get()), STDERR_FILENO);
        if (job) {
            for (std::FILE* f : {job.get(), result.get()}) ::fcntl(::fileno(f), F_SETFD, 0);  // kept across exec
            ::execl(tetgen_worker().c_str(), "mavr-tetgen", job_arg.c_str(), result_arg.c_str(), nullptr);
        }
        run_and_exit(switches, in, ::fileno(result.get()));  // no worker, or exec failed
    }

    int wstatus = 0;
    while (::waitpid(pid, &wstatus, 0) < 0)
        if (errno != EINTR) return Failure{0, fmt::format("lost TetGen's process: {}", std::strerror(errno))};
    const std::string said = first_message_line(chatter.get());
    const std::string detail = said.empty() ? std::string() : fmt::format("; it said: \"{}\"", said);
    if (WIFSIGNALED(wstatus))
        return Failure{0, fmt::format("TetGen crashed (signal {}){}", WTERMSIG(wstatus), detail)};
    const int status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : kUnknownThrow;
    if (status > kTetgenCode && status < kUnknownThrow) {
        const int code = status - kTetgenCode;
        return Failure{code, tetgen_code_meaning(code) + detail};
    }
    if (status == kBadJob) return run_child(switches, in, TetgenChild::Forked);
    if (status != 0) return Failure{0, fmt::format("TetGen failed (status {}){}", status, detail)};
    auto mesh = read_result(::fileno(result.get()));
    if (!mesh) return Failure{0, "TetGen's output could not be read back"};
    return std::move(*mesh);
}

}  // namespace

std::variant<Result, Failure> run(const std::string& switches, tetgenio& in) {
    return run_child(switches, in, TetgenChild::Worker);
}

}  // namespace mavr::tetgen_process
