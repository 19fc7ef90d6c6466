// TetGen (Hang Si, libtet 1.5) run in a process of its own. The child side
// (tetgen_process.cpp) is shared by the library's forked child and the
// mavr-tetgen worker it execs; the parent side, run() (tetgen_launch.cpp), is
// the library's alone.
//
// TetGen 1.5.0 reports a failure by freeing its memory and throwing an int
// (terminatetetgen()); the unwinding then destroys its tetgenmesh, which frees
// the same memory again and crashes (it also asserts on some degenerate
// inputs). So TetGen runs in a child process, on a thread of its own with no
// exception handler on the stack: a throw goes straight to a terminate handler
// that exits with TetGen's code, unwinding nothing. Whatever TetGen does, the
// caller's process is untouched. The result goes back through a file: the
// output arrays, each preceded by its length (write_result).
//
// The forked child first execs the worker when it is there (the job, the PLC
// and TetGen's switches, goes through a file too: write_job / read_job): a
// fresh address space holds TetGen's pools alone, where a forked child's
// resident set starts as a copy of the caller's and is the peak of the run
// (hand.mesh at 2x: 30.9 MB forked, see tetgen_launch.cpp).
#pragma once

#define TETLIBRARY
#include <tetgen.h>

#include <mavr/types.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mavr::tetgen_process {

// exit statuses of the child
constexpr int kTetgenCode = 64;  // + TetGen's code (1..10)
constexpr int kUnknownThrow = 100;
constexpr int kWriteFailed = 101;
constexpr int kNoThread = 102;
constexpr int kBadJob = 103;

bool write_all(int fd, const void* data, std::size_t bytes);
bool read_all(int fd, void* data, std::size_t bytes);

/// TetGen's output, as plain arrays.
struct Result {
    std::vector<Vec3> points;
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<std::array<int, 4>> neighbors;  ///< across the face opposite corner i; -1: none
    std::size_t num_trifaces = 0;               ///< with -d: the triangles found intersecting
};

/// TetGen's output arrays (points, tets, neighbours, with -d the number of
/// intersecting triangles found), each preceded by its length.
bool write_result(int fd, const tetgenio& out);
/// Reads them back from the start of fd; nullopt when the file is short or
/// a tet names a point that is not there.
std::optional<Result> read_result(int fd);

/// Makes f the triangle (a, b, c): one polygon of three vertices (tetgenio
/// frees them).
void set_triangle(tetgenio::facet& f, int a, int b, int c);

/// The job: TetGen's switches and the PLC of `in` (points, triangular facets
/// of one polygon, hole points), at the file's current position.
bool write_job(int fd, const std::string& switches, const tetgenio& in);
/// Reads a job from the start of fd into `in` (which then owns the arrays).
bool read_job(int fd, std::string& switches, tetgenio& in);

/// Why TetGen gave no result.
struct Failure {
    int code = 0;      ///< TetGen's error code (3: self-intersection), 0 when it did not give one
    std::string what;  ///< for the user
};

/// The parent side: runs tetrahedralize(switches, in) in a child process
/// (the mavr-tetgen worker for large PLCs, else a forked child), whatever
/// TetGen does leaving the caller untouched and its stdout silent.
std::variant<Result, Failure> run(const std::string& switches, tetgenio& in);

/// Runs tetrahedralize(switches, in) on a thread of its own, writes the
/// result to result_fd and exits the process (status 0, or one above).
[[noreturn]] void run_and_exit(const std::string& switches, tetgenio& in, int result_fd);

}  // namespace mavr::tetgen_process
