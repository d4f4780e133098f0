// `hmps bench kernel`: cost of a full step (stress, force, viscosity, update) per neighbour entry.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>
#include <vector>

#include "bench/bench.hpp"
#include "solver/kernels.hpp"
#include "solver/lattice.hpp"

namespace hmps::bench {

namespace {

using namespace hmps::solver;

Model cube_model(int side, double l0) {
  const Box b{Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(side * l0)};
  const Eigen::Matrix3Xd X = fill_boxes({b}, l0);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  for (int i = 0; i < X.cols(); ++i)
    if (X(0, i) < l0) fixed[i] = kFixX | kFixY | kFixZ;
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, X.cols());
  return build_model(X, l0, 2.1, Material{}, fixed, load);
}

}  // namespace

int run_kernel(const BenchOptions& a) {
  const unsigned cores = std::thread::hardware_concurrency();
  std::printf("hmps bench kernel: %u hardware threads, OpenMP max %d\n", cores,
              omp_get_num_procs());
  std::printf(
      "| threads | particles | entries | full-stencil share | ns/entry/step (median of %d) | "
      "min | max |\n|---|---|---|---|---|---|---|\n",
      a.repeats);
  nlohmann::json rows = nlohmann::json::array();
  for (int side : {15, 32}) {
    const Model m = cube_model(side, 0.001);
    long interior = std::count(m.kind.begin(), m.kind.end(), StencilKind::full);
    State st = make_state(m);
    std::mt19937 rng(7);
    std::normal_distribution<double> nd(0, 1e-9);
    for (int i = 0; i < m.n; ++i)
      for (int c = 0; c < 3; ++c) st.u(c, i) = nd(rng), st.v(c, i) = nd(rng);
    StepParams p;
    p.dt = 1e-8;
    p.visc = 1e5;                    // a viscosity pass is included
    const long target = 40'000'000;  // entry-steps per repeat
    const int steps = std::max<long>(5, target / m.entries());
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<double> ns;
      for (int r = 0; r < a.repeats + 1; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int s = 0; s < steps; ++s) {
          compute_stress(m, st);
          force_and_update(m, st, p);
        }
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r > 0) ns.push_back(el * 1e9 / (double(steps) * m.entries()));  // first is warm-up
      }
      std::sort(ns.begin(), ns.end());
      const double med = ns[ns.size() / 2];
      std::printf("| %d | %d | %d | %.2f | %.3f | %.3f | %.3f |\n", threads, m.n, m.entries(),
                  double(interior) / m.n, med, ns.front(), ns.back());
      rows.push_back({{"threads", threads},
                      {"particles", m.n},
                      {"entries", m.entries()},
                      {"ns_per_entry_step", med},
                      {"cores", cores}});
    }
  }
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
