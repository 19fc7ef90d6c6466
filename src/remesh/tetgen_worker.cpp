// mavr-tetgen: the process the imaginary layer's TetGen runs in
// (remesh/tetgen_process.hpp says why). Started by mavr, not by users: it
// reads its job from file descriptor JOB_FD and writes TetGen's result to
// RESULT_FD; TetGen's messages go to its standard output.
#include "remesh/tetgen_process.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
    using namespace mavr::tetgen_process;
    if (argc != 3) {
        std::fprintf(stderr, "mavr-tetgen: run by mavr for its imaginary layer (usage: mavr-tetgen JOB_FD RESULT_FD)\n");
        return 2;
    }
    const int job_fd = std::atoi(argv[1]), result_fd = std::atoi(argv[2]);
    std::string switches;
    tetgenio in;
    if (!read_job(job_fd, switches, in)) return kBadJob;
    run_and_exit(switches, in, result_fd);
}
