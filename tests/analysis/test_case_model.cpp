// Loads placed on faces (analysis/case_model.cpp): the resultant, the first moment on the face,
// the refusal of a region off its face, and the convergence against beam theory.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "analysis/analysis.hpp"
#include "io/output.hpp"
#include "solver/newton.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;
using nlohmann::json;

namespace {

// the input tests' cantilever (clamped layers x < 0, square section b), length L, loaded by
// `force` on its last layer, on the +x face when `face`
json bar(double L, double l0, double b, const Eigen::Vector3d& force, bool face) {
  json d = read_json_file(HMPS_TEST_DATA "/small_cantilever.json");
  d["lattice"]["l0"] = l0;
  d["lattice"]["boxes"][0]["max"] = {L, b, b};
  d["constraints"][0]["region"]["box"]["max"] = {0, b, b};
  d["loads"][0]["region"]["box"] = {{"min", {L - l0, 0, 0}}, {"max", {L, b, b}}};
  d["loads"][0]["force"] = {force[0], force[1], force[2]};
  if (face) d["loads"][0]["face"] = "+x";
  d.erase("output");
  return d;
}

// the linear compliance f · u [J]
double compliance(const json& doc) {
  const PreparedCase pc = prepare_case(parse_case(doc, "test.json"));
  const Model& m = pc.cm.model;
  State st = make_state(m, Motion::statics);
  NewtonOptions o;
  o.linear = true;
  o.tolerance = 1e-9;
  REQUIRE(solve_newton(m, st, o).stop == Stop::converged);
  return (m.load.array() * st.u.array()).sum();
}

}  // namespace

TEST_CASE("a face load keeps its resultant and has its first moment on the face", "[input]") {
  const double L = 0.04, l0 = 0.004;
  const Eigen::Vector3d F(0.3, -0.2, -1.0);
  const Model m = prepare_case(parse_case(bar(L, l0, 0.012, F, true), "t.json")).cm.model;
  const Eigen::Vector3d sum = m.load.rowwise().sum();
  REQUIRE((sum - F).norm() < 1e-12 * F.norm());
  // Σ_k x_k f_k = x_face F: the load acts at x = L, not at the centres x = L − l0/2
  const Eigen::Matrix3d moment = m.X * m.load.transpose();
  for (int a = 0; a < 3; ++a) REQUIRE(std::abs(moment(0, a) - L * F[a]) < 1e-12 * L);
  // the centre-placed load's moment is l0/2 short
  const Model c = prepare_case(parse_case(bar(L, l0, 0.012, F, false), "t.json")).cm.model;
  REQUIRE(std::abs((c.X * c.load.transpose())(0, 2) - (L - l0 / 2) * F[2]) < 1e-12 * L);
  // with the quadratic fit the load also does the work of a quadratic field at the face:
  // Σ_k x_k² f_k = L² F (the linear fit's extrapolation is only exact for linear fields)
  json q = bar(L, l0, 0.012, F, true);
  q["lattice"]["fit"] = "quadratic";
  const Model mq = prepare_case(parse_case(q, "t.json")).cm.model;
  REQUIRE((Eigen::Vector3d(mq.load.rowwise().sum()) - F).norm() < 1e-12 * F.norm());
  const Eigen::Matrix3d mq1 = mq.X * mq.load.transpose();
  const Eigen::RowVectorXd x2 = mq.X.row(0).array().square();
  const Eigen::MatrixXd x2f = x2 * mq.load.transpose();
  const Eigen::MatrixXd x2f_linear =
      Eigen::RowVectorXd(m.X.row(0).array().square()) * m.load.transpose();
  for (int a = 0; a < 3; ++a) {
    REQUIRE(std::abs(mq1(0, a) - L * F[a]) < 1e-10 * L);
    REQUIRE(std::abs(x2f(0, a) - L * L * F[a]) < 1e-10 * L * L);
  }
  REQUIRE(std::abs(x2f_linear(0, 2) - L * L * F[2]) > 1e-4 * L * L * std::abs(F[2]));
}

TEST_CASE("a face load on particles off that face is refused with its path", "[input]") {
  json d = bar(0.04, 0.004, 0.012, Eigen::Vector3d(0, 0, -1), true);
  d["loads"][0]["face"] = "-x";
  REQUIRE_THROWS_WITH(prepare_case(parse_case(d, "t.json")),
                      Catch::StartsWith("/loads/0/face: the particle at") &&
                          Catch::Contains("neighbour on its -x side"));
  d["loads"][0]["face"] = "+y";  // the tip layer's inner particles have +y neighbours
  REQUIRE_THROWS_WITH(prepare_case(parse_case(d, "t.json")), Catch::StartsWith("/loads/0/face"));
  d["loads"][0]["face"] = "x";
  REQUIRE_THROWS_WITH(parse_case(d, "t.json"), Catch::StartsWith("/loads/0/face"));
}

TEST_CASE("an end load on the face converges to beam theory faster than one on the centres",
          "[physics]") {
  // a clamped bar 0.04 × 0.012 × 0.012 m (three particles across at l0 = 0.004): an end shear
  // against Timoshenko (κ = 5/6) and an end pull against F L / (E A); the continuum FE of the
  // same stated problem (CalculiX, docs/results.md "Where the load acts") lies 2.0 % (bending) and
  // 0.6 % (tension) below them
  const double L = 0.04, b = 0.012, E = 210e9, G = E / 2.6, A = b * b, I = b * b * b * b / 12;
  const double bending = L * L * L / (3 * E * I) + L / (5.0 / 6 * G * A);  // per N²
  const double tension = L / (E * A);
  for (double l0 : {0.004, 0.002}) {
    const double bc = compliance(bar(L, l0, b, {0, 0, -1}, false)) / bending;
    const double bf = compliance(bar(L, l0, b, {0, 0, -1}, true)) / bending;
    const double tc = compliance(bar(L, l0, b, {1, 0, 0}, false)) / tension;
    const double tf = compliance(bar(L, l0, b, {1, 0, 0}, true)) / tension;
    INFO("l0 " << l0 << ": bending centre " << bc << " face " << bf << ", tension centre " << tc
               << " face " << tf);
    // measured: bending 0.837 / 0.965 (l0 = 0.004), 0.915 / 0.984 (0.002); tension
    // 0.961 / 1.045, 0.972 / 1.015
    REQUIRE(std::abs(bf - 1) < 0.5 * std::abs(bc - 1));
    REQUIRE(std::abs(bf - 1) < 0.04);
    REQUIRE(std::abs(tf - 1) < 0.05);
  }
}

namespace {

// the stated suite's deep cantilever (0.4 × 0.1 × 0.2 m, L / h = 2, scripts/stated_suite.py),
// the end face loaded by 1 kN in −z; clamped on x = 0 by a face constraint or by a block of
// fixed particles four layers thick beyond it
json deep_beam(double l0, bool face_clamp, bool quadratic) {
  json d = read_json_file(HMPS_TEST_DATA "/small_cantilever.json");
  d.erase("output");
  d["lattice"]["l0"] = l0;
  d["lattice"]["boxes"] = {{{"min", {face_clamp ? 0.0 : -4 * l0, 0, 0}}, {"max", {0.4, 0.1, 0.2}}}};
  if (quadratic) d["lattice"]["fit"] = "quadratic";
  d["constraints"][0]["region"]["box"] =
      face_clamp ? json{{"min", {0, 0, 0}}, {"max", {l0, 0.1, 0.2}}}
                 : json{{"min", {-4 * l0, 0, 0}}, {"max", {0, 0.1, 0.2}}};
  if (face_clamp) d["constraints"][0]["face"] = "-x";
  d["loads"][0]["region"]["box"] = {{"min", {0.4 - l0, 0, 0}}, {"max", {0.4, 0.1, 0.2}}};
  d["loads"][0]["force"] = {0, 0, -1000};
  d["loads"][0]["face"] = "+x";
  return d;
}

}  // namespace

TEST_CASE("a face clamp holds the face by fixed points without energy at its voxel faces",
          "[input]") {
  const double l0 = 0.02;
  const PreparedCase pc = prepare_case(parse_case(deep_beam(l0, true, false), "t.json"));
  const Model& m = pc.cm.model;
  const int layer = 5 * 10;  // the particles of the clamped layer
  REQUIRE(pc.cm.clamp_points == layer);
  const int n = m.n - layer;
  REQUIRE(m.scale.size() == static_cast<size_t>(m.n));
  for (int i = 0; i < m.n; ++i) {
    CAPTURE(i);
    if (i < n) {  // the lattice: free (the layer too), full stiffness
      REQUIRE(m.fixed[i] == 0);
      REQUIRE(m.scale[i] == 1.0);
    } else {  // a point on x = 0, every component fixed, no energy of its own
      REQUIRE(m.X(0, i) == Approx(0).margin(1e-12));
      REQUIRE(m.fixed[i] == (kFixX | kFixY | kFixZ));
      REQUIRE(m.scale[i] == 0.0);
    }
  }
  // a point enters its neighbours' fits but carries no strain energy of its own
  State st = make_state(m, Motion::statics);
  st.u.col(n).setConstant(1e-4);
  const double fits_only = compute_stress(m, st).elastic_energy;
  REQUIRE(fits_only > 0);
  Model own = m;
  own.scale[n] = 1;
  State st2 = make_state(own, Motion::statics);
  st2.u = st.u;
  REQUIRE(compute_stress(own, st2).elastic_energy > 1.01 * fits_only);
  // the held face must be a face of the lattice
  json bad = deep_beam(l0, true, false);
  bad["constraints"][0]["face"] = "+x";  // the layer's +x side has neighbours
  REQUIRE_THROWS_WITH(prepare_case(parse_case(bad, "t.json")),
                      Catch::StartsWith("/constraints/0/face: the particle at"));
  bad["constraints"][0]["face"] = "x";
  REQUIRE_THROWS_WITH(parse_case(bad, "t.json"), Catch::StartsWith("/constraints/0/face"));
}

TEST_CASE("a face clamp acts on the face: the deep cantilever within 1 % of FE at 5 across",
          "[physics]") {
  // CalculiX C3D8I of the stated problem at 10 across (scripts/clamp_offset.py; 20 across is
  // 0.14 % lower): a block of fixed particles acts as a clamp about 0.23 l0 beyond the face, a
  // first-order error of +3.1 % (quadratic fit) and +3.7 % (linear) here; measured with the face
  // clamp: +0.30 % and −0.66 %
  const double fe = 1.7822146e-3;
  for (bool quadratic : {false, true}) {
    CAPTURE(quadratic);
    const double face = compliance(deep_beam(0.02, true, quadratic)) / fe - 1;
    const double block = compliance(deep_beam(0.02, false, quadratic)) / fe - 1;
    INFO("C / FE - 1: face clamp " << face << ", block " << block);
    REQUIRE(std::abs(face) < 0.01);
    REQUIRE(std::abs(face) < 0.3 * std::abs(block));
  }
}

TEST_CASE("a section between lattice planes is as stiff as its true area", "[input]") {
  // a bar 0.2 m long, 0.04 m deep and b wide (l0 = 0.01: b = 0.045 puts a face through a row of
  // centres), clamped on x = 0, pulled on its end face by 1 kN: the compliance times the area
  // is the same for the voxel-aligned widths 0.04 and 0.05 and for 0.045, where the particles
  // strictly inside make it 0.04 (12 % too stiff)
  const double l0 = 0.01;
  auto tension = [&](double b) {
    json d = read_json_file(HMPS_TEST_DATA "/small_cantilever.json");
    d.erase("output");
    d["lattice"]["l0"] = l0;
    d["lattice"]["boxes"] = {{{"min", {0, 0, 0}}, {"max", {0.2, b, 0.04}}}};
    d["constraints"][0]["region"]["box"] = {{"min", {0, 0, 0}}, {"max", {l0, b, 0.04}}};
    d["constraints"][0]["face"] = "-x";
    d["loads"][0]["region"]["box"] = {{"min", {0.2 - l0, 0, 0}}, {"max", {0.2, b, 0.04}}};
    d["loads"][0]["force"] = {1000, 0, 0};
    d["loads"][0]["face"] = "+x";
    const PreparedCase pc = prepare_case(parse_case(d, "t.json"));
    // the face load keeps its resultant where its particles' face areas differ
    REQUIRE(pc.cm.model.load.rowwise().sum()[0] == Approx(1000).epsilon(1e-12));
    return std::make_pair(compliance(d) * b, pc.cm.weighted_particles);
  };
  const auto [c4, w4] = tension(0.04);
  const auto [c5, w5] = tension(0.05);
  const auto [c45, w45] = tension(0.045);
  INFO("C b: " << c4 << " " << c45 << " " << c5);
  REQUIRE(w4 == 0);
  REQUIRE(w5 == 0);
  REQUIRE(w45 == 20 * 4);  // the row on the face y = 0.045
  REQUIRE(std::abs(c45 / c4 - 1) < 0.01);
  REQUIRE(std::abs(c45 / c5 - 1) < 0.01);
}

TEST_CASE("particles.vtu shows the weights where some differ from 1", "[input]") {
  json d = read_json_file(HMPS_TEST_DATA "/small_cantilever.json");
  d.erase("output");
  d["lattice"]["l0"] = 0.01;
  d["lattice"]["boxes"] = {{{"min", {-0.02, 0, 0}}, {"max", {0.1, 0.025, 0.02}}}};
  d["constraints"][0]["region"]["box"] = {{"min", {-0.02, 0, 0}}, {"max", {0, 0.025, 0.02}}};
  d["loads"][0]["region"]["box"] = {{"min", {0.09, 0, 0}}, {"max", {0.1, 0.025, 0.02}}};
  d["solver"] = {{"strategy", "newton"}};
  const auto dir = std::filesystem::temp_directory_path() / "hmps_test_weight_vtu";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RunOptions ro;
  ro.out_dir = dir;
  const PreparedCase pc = prepare_case(parse_case(d, "t.json"));
  run_analysis(pc, ro);
  const VtuPoints v = read_vtu_points(dir / "frame_0.vtu", "weight");
  REQUIRE(v.array.cols() == pc.cm.model.n);
  int half = 0;
  for (Eigen::Index i = 0; i < v.array.cols(); ++i) {
    REQUIRE(v.array(0, i) == pc.cm.model.scale[i]);
    half += v.array(0, i) == 0.5;
  }
  REQUIRE(half == 12 * 2);  // the row on the face y = 0.025 (2.5 spacings)
  std::filesystem::remove_all(dir);
}
