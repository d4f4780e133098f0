#include <catch2/catch.hpp>

#include "analysis/analysis.hpp"
#include "solver/block_jacobi.hpp"
#include "solver/cg.hpp"
#include "solver/newton.hpp"
#include "test_helpers.hpp"

using namespace hmps;

TEST_CASE("Newton reaches the dynamic relaxation equilibrium", "[newton][slow]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json");
  const AnalysisResult dr = run_analysis(prepare_case(spec), RunOptions{});
  spec.solver.strategy = Strategy::newton;
  const AnalysisResult nw = run_analysis(prepare_case(spec), RunOptions{});
  REQUIRE(dr.solve.stop == Stop::converged);
  REQUIRE(nw.solve.stop == Stop::converged);
  INFO("relaxation " << dr.probes[0] << ", newton " << nw.probes[0] << " (" << nw.cg_iterations
                     << " CG iterations)");
  REQUIRE(nw.probes[0] == Approx(dr.probes[0]).epsilon(1e-5));
}

TEST_CASE("the diagonal blocks of K equal the tangent's", "[newton]") {
  // at the reference state K e = −V df(e); probing with unit vectors on a few particles
  solver::Model m = test::box_model(6, 5, 5);
  m.stabilisation = GENERATE(0.0, 1.5);
  if (GENERATE(false, true)) test::random_scale(m, 15);
  CAPTURE(m.stabilisation, m.scale.size());
  solver::State s = solver::make_state(m);
  solver::compute_stress(m, s);
  const auto D = solver::stiffness_diagonal_blocks(m);
  solver::TangentScratch scratch;
  Eigen::Matrix3Xd df;
  for (int i : {0, 7, m.n / 2, m.n - 1})
    for (int b = 0; b < 3; ++b) {
      Eigen::Matrix3Xd e = Eigen::Matrix3Xd::Zero(3, m.n);
      e(b, i) = 1;
      solver::tangent_product(m, s, e, scratch, df);
      const Eigen::Vector3d col = -m.volume * df.col(i);
      const Eigen::Map<const Eigen::Matrix3d> B(D.col(i).data());
      REQUIRE((B.col(b) - col).norm() < 1e-9 * B.norm());
    }
  // restricted to flagged rows (the support release's): the same values to the bit there, zero
  // elsewhere
  std::vector<std::uint8_t> rows(m.n, 0);
  for (int i = 0; i < m.n; i += 7) rows[i] = 1;
  const auto Dr = solver::stiffness_diagonal_blocks(m, &rows);
  for (int i = 0; i < m.n; ++i)
    if (rows[i])
      REQUIRE((Dr.col(i) - D.col(i)).cwiseAbs().maxCoeff() == 0);
    else
      REQUIRE(Dr.col(i).isZero(0));
}

TEST_CASE("block-Jacobi CG reaches the same equilibrium in fewer iterations", "[newton]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  const PreparedCase pc =
      prepare_case(load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json"));
  NewtonOptions plain, jacobi;
  plain.preconditioner = Preconditioner::none;
  jacobi.preconditioner = Preconditioner::block_jacobi;
  NewtonStats sp, sj;
  State a = make_state(pc.cm.model), b = make_state(pc.cm.model);
  REQUIRE(solve_newton(pc.cm.model, a, plain, &sp).stop == Stop::converged);
  REQUIRE(solve_newton(pc.cm.model, b, jacobi, &sj).stop == Stop::converged);
  INFO("CG iterations: plain " << sp.cg_iterations << ", block Jacobi " << sj.cg_iterations);
  REQUIRE((a.u - b.u).norm() < 1e-5 * a.u.norm());
  REQUIRE(sj.cg_iterations < sp.cg_iterations);
}

TEST_CASE("the linear solve is linear in the load and matches Newton at small loads",
          "[newton][slow]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  PreparedCase pc =
      prepare_case(load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json"));
  Model& m = pc.cm.model;
  NewtonOptions lin, nl;
  lin.linear = true;
  lin.tolerance = nl.tolerance = 1e-9;
  State a = make_state(m), b = make_state(m), c = make_state(m);
  REQUIRE(solve_newton(m, a, lin).stop == Stop::converged);
  REQUIRE(solve_newton(m, b, nl).stop == Stop::converged);
  // the strain energies per particle add up to the stress pass's elastic energy
  const double w = compute_stress(m, a).elastic_energy;
  REQUIRE(m.volume * strain_energy_density(m, a).sum() == Approx(w).epsilon(1e-12));
  // at 5 mN the tip moves 4e-10 m: geometric nonlinearity is far below the tolerance
  REQUIRE((a.u - b.u).norm() < 1e-7 * b.u.norm());
  // 2e7 times the load (100 kN, P L² / EI ≈ 0.23): the linear answer scales exactly, the
  // nonlinear one does not
  m.load *= 2e7;
  State d = make_state(m);
  REQUIRE(solve_newton(m, c, lin).stop == Stop::converged);
  REQUIRE(solve_newton(m, d, nl).stop == Stop::converged);
  REQUIRE((c.u - 2e7 * a.u).norm() < 1e-7 * c.u.norm());
  const double tip_lin = c.u.row(2).minCoeff(), tip_nl = d.u.row(2).minCoeff();
  INFO("tip w at 100 kN: linear " << tip_lin << ", nonlinear " << tip_nl);
  // measured 7e-4 (the elastica gives 6e-3 here); a linear
  // solve posing as the nonlinear one would give < 1e-7
  REQUIRE(std::abs(tip_nl - tip_lin) > 2e-4 * std::abs(tip_lin));
}

TEST_CASE("stabilised model: relaxation and Newton reach the same equilibrium", "[newton][slow]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json");
  spec.stabilisation = kDefaultStabilisation;
  const AnalysisResult dr = run_analysis(prepare_case(spec), RunOptions{});
  spec.solver.strategy = Strategy::newton;
  const AnalysisResult nw = run_analysis(prepare_case(spec), RunOptions{});
  REQUIRE(dr.solve.stop == Stop::converged);
  REQUIRE(nw.solve.stop == Stop::converged);
  INFO("relaxation " << dr.probes[0] << " (" << dr.solve.last.step << " steps), newton "
                     << nw.probes[0] << " (" << nw.cg_iterations << " CG iterations)");
  REQUIRE(nw.probes[0] == Approx(dr.probes[0]).epsilon(1e-5));
  // stiffer than the seed model's 4.338e-10 m, toward the continuum's ≈ 3.18e-10 m
  REQUIRE(-nw.probes[0] < 3.3e-10);
}

TEST_CASE("FIRE and ADR reach the Newton equilibrium in a fraction of the relaxation steps",
          "[newton]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json");
  spec.stabilisation = kDefaultStabilisation;
  spec.solver.strategy = GENERATE(Strategy::fire, Strategy::adr);
  CAPTURE(strategy_name(spec.solver.strategy));
  const AnalysisResult fire = run_analysis(prepare_case(spec), RunOptions{});
  spec.solver.strategy = Strategy::newton;
  spec.solver.tolerance = 1e-10;
  const AnalysisResult nw = run_analysis(prepare_case(spec), RunOptions{});
  REQUIRE(fire.solve.stop == Stop::converged);
  REQUIRE(nw.solve.stop == Stop::converged);
  INFO("FIRE " << fire.probes[0] << " in " << fire.solve.last.step << " steps, Newton "
               << nw.probes[0]);
  REQUIRE(fire.probes[0] == Approx(nw.probes[0]).epsilon(1e-5));
  // MPS-viscosity relaxation needs 16,930 steps on this case (README); FIRE measured 1,102,
  // ADR 1,794
  REQUIRE(fire.solve.last.step < 4000);
}
