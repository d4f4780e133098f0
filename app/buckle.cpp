// `hmps buckle CASE --out DIR`: linearised buckling load factors and modes of an analysis case.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "solver/analysis.hpp"
#include "solver/buckling.hpp"
#include "solver/output.hpp"

namespace hmps::app {

int run_buckle(const BuckleArgs& a) {
  using namespace hmps::solver;
  PreparedCase pc;
  try {
    AnalysisCase spec = load_case(a.case_file);
    spec.solver.strategy = Strategy::newton;  // no time step needed
    pc = prepare_case(spec);
  } catch (const InputError& e) {
    std::fprintf(stderr, "hmps buckle: %s: %s\n", a.case_file.c_str(), e.what());
    return 2;
  }
  if (const std::string err = prepare_output_dir(a.out_dir); !err.empty()) {
    std::fprintf(stderr, "hmps buckle: %s\n", err.c_str());
    return 2;
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  const Model& m = pc.cm.model;
  BucklingOptions bo;
  bo.modes = a.modes;
  const auto t0 = std::chrono::steady_clock::now();
  const BucklingResult br = linear_buckling(m, bo);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json s;
  s["case"] = pc.spec.name;
  s["particles"] = m.n;
  s["stabilisation"] = m.stabilisation;
  s["ok"] = br.ok;
  s["message"] = br.message;
  s["reference_load_N"] = m.load.rowwise().sum().norm();
  s["load_factors"] = br.load_factors;
  std::vector<double> crit;
  for (double l : br.load_factors) crit.push_back(l * m.load.rowwise().sum().norm());
  s["critical_loads_N"] = crit;
  s["cg_iterations"] = br.cg_iterations;
  s["wall_s"] = wall;
  namespace fs = std::filesystem;
  for (size_t k = 0; k < br.modes.size(); ++k) {
    const Eigen::Matrix3Xd& phi = br.modes[k];
    std::vector<VtuField> fields{{"mode", 3, phi.data()}};
    Eigen::VectorXd ind = br.indicator;
    if (k == 0) fields.push_back({"buckling_indicator", 1, ind.data()});
    write_file_atomic(fs::path(a.out_dir) / ("mode_" + std::to_string(k + 1) + ".vtu"),
                      vtu_points(m.X, fields));
  }
  write_file_atomic(fs::path(a.out_dir) / "summary.json", s.dump(2) + "\n");
  if (!br.ok) {
    std::fprintf(stderr, "hmps buckle: %s\n", br.message.c_str());
    return 1;
  }
  std::printf("%s: %d particles; load factors", pc.spec.name.c_str(), m.n);
  for (size_t k = 0; k < br.load_factors.size(); ++k)
    std::printf(" %.5g (%.5g N)", br.load_factors[k], crit[k]);
  std::printf("; %ld CG iterations, %.2f s\n", br.cg_iterations, wall);
  return 0;
}

}  // namespace hmps::app
