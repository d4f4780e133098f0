// The world of a build without HMPS_MPI: one rank, no session, the serial solve.
#include <omp.h>

#include <cstdlib>

#include "world.hpp"

namespace hmps::distributed {

Session::Session() = default;
Session::~Session() = default;

World world() { return {}; }

int threads_per_rank() { return omp_get_num_procs(); }

void abort_world(int code) { std::exit(code); }

solver::StaticSolve static_solve() { return {}; }

}  // namespace hmps::distributed
