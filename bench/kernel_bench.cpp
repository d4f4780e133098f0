// `hmps bench kernel`: cost per neighbour entry of a full explicit step (stress, force, viscosity,
// update) and of the tangent product, with the quad passes and row by row.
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

// median over `repeats` (after one warm-up) of fn's wall time [s]
template <class Fn>
double median_time(int repeats, Fn fn) {
  std::vector<double> t;
  for (int r = 0; r < repeats + 1; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r > 0) t.push_back(el);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

int run_kernel(const BenchOptions& a) {
  const unsigned cores = std::thread::hardware_concurrency();
  std::printf("hmps bench kernel: %u hardware threads, OpenMP max %d\n", cores,
              omp_get_num_procs());
  std::printf(
      "ns per neighbour entry per pass (median of %d): *step* = stress pass + fused force, "
      "viscosity and update (explicit dynamics), *tangent* = K du at the reference state "
      "(the static solves' product); *quads* = the kernels' four-row passes (Model::quads), "
      "*rows* = the same model row by row\n\n",
      a.repeats);
  std::printf(
      "| model | threads | particles | entries | in quads | step, rows | step, quads | "
      "tangent, rows | tangent, quads |\n|---|---|---|---|---|---|---|---|---|\n");
  nlohmann::json rows = nlohmann::json::array();
  for (const double stab : {0.0, kDefaultStabilisation}) {
    for (int side : {15, 32}) {
      Model with = cube_model(side, 0.001);
      with.stabilisation = stab;
      Model without = with;
      without.quads.clear();
      const long in_quads = 4 * std::count(with.quads.begin(), with.quads.end(), 1);
      State st = make_state(with);
      std::mt19937 rng(7);
      std::normal_distribution<double> nd(0, 1e-9);
      for (int i = 0; i < with.n; ++i)
        for (int c = 0; c < 3; ++c) st.u(c, i) = nd(rng), st.v(c, i) = nd(rng);
      const Eigen::Matrix3Xd du = st.u;
      StepParams p;
      p.dt = 1e-8;
      p.visc = 1e5;                    // a viscosity pass is included
      const long target = 40'000'000;  // entry-passes per repeat
      const int steps = std::max<long>(5, target / with.entries());
      const double per = 1e9 / (double(steps) * with.entries());
      for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        double step[2], tangent[2];
        for (int v = 0; v < 2; ++v) {
          const Model& m = v ? with : without;
          State s = st;
          TangentScratch sc;
          Eigen::Matrix3Xd df;
          step[v] = per * median_time(a.repeats, [&] {
                      for (int k = 0; k < steps; ++k) {
                        compute_stress(m, s);
                        force_and_update(m, s, p);
                      }
                    });
          tangent[v] = per * median_time(a.repeats, [&] {
                         for (int k = 0; k < steps; ++k) tangent_product(m, State{}, du, sc, df);
                       });
        }
        const char* name = stab > 0 ? "stabilised (c = 3.5)" : "plain (c = 0)";
        std::printf("| %s | %d | %d | %d | %.0f %% | %.3f | %.3f | %.3f | %.3f |\n", name, threads,
                    with.n, with.entries(), 100.0 * in_quads / with.n, step[0], step[1], tangent[0],
                    tangent[1]);
        rows.push_back({{"model", name},
                        {"threads", threads},
                        {"particles", with.n},
                        {"entries", with.entries()},
                        {"in_quads", double(in_quads) / with.n},
                        {"ns_per_entry_step_rows", step[0]},
                        {"ns_per_entry_step", step[1]},
                        {"ns_per_entry_tangent_rows", tangent[0]},
                        {"ns_per_entry_tangent", tangent[1]},
                        {"cores", cores}});
      }
    }
  }
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
