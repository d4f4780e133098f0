// The CalculiX judge: a voxel cantilever against Timoshenko, the two placements, failures.
#include <catch2/catch.hpp>
#include <cmath>

#include "studies/fe_reference.hpp"

using namespace hmps;
using namespace hmps::studies;

namespace {

// a 40 × 4 × 4 voxel cantilever (L = 0.2 m, h = 0.02 m), clamped at x = 0, P = 100 N in −z on
// the end face x = L
FeProblem voxel_cantilever() {
  FeProblem p;
  p.l0 = 0.005;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) p.voxel.emplace_back(i, j, k);
  const int n = static_cast<int>(p.voxel.size());
  p.fixed.assign(n, 0);
  p.force = Eigen::Matrix3Xd::Zero(3, n);
  for (int v = 0; v < n; ++v) {
    if (p.voxel[v][0] == 0) p.fixed[v] = 7;
    if (p.voxel[v][0] == 39) p.force(2, v) = -100.0 / 16;
  }
  io::Support s;
  s.region.lo = Eigen::Vector3d(0, 0, 0);
  s.region.hi = Eigen::Vector3d(0.005, 0.02, 0.02);
  s.fix = 7;
  p.supports = {s};
  io::Load l;
  l.region.lo = Eigen::Vector3d(0.195, 0, 0);
  l.region.hi = Eigen::Vector3d(0.2, 0.02, 0.02);
  l.force = Eigen::Vector3d(0, 0, -100);
  p.loads = {l};
  return p;
}

// Timoshenko's tip compliance P δ of a cantilever of span L
double timoshenko(double span, const solver::Material& m) {
  const double h = 0.02, area = h * h, inertia = h * h * h * h / 12, P = 100;
  const double nu = m.poisson_ratio, kappa = 10 * (1 + nu) / (12 + 11 * nu);
  return P * P *
         (span * span * span / (3 * m.youngs_modulus * inertia) +
          span / (kappa * m.shear_modulus() * area));
}

}  // namespace

TEST_CASE("the CalculiX judge: a voxel cantilever against Timoshenko", "[studies][fe]") {
  REQUIRE(fe_available());  // scripts/setup.sh installs calculix-ccx
  const FeProblem p = voxel_cantilever();
  FeOptions o;
  o.placement = FePlacement::faces;
  const FeResult faces = fe_compliance(p, o);
  REQUIRE(faces.ok);
  CHECK(faces.elements == 640);
  CHECK(faces.fixed_nodes == 25);
  CHECK(faces.loaded_nodes == 25);
  // clamped on the x = 0 face, loaded on the x = L face: the span is L (the clamp's restrained
  // Poisson contraction makes FE a little stiffer)
  const double ratio = faces.compliance / timoshenko(0.2, p.material);
  INFO("FE faces / Timoshenko(L) = " << ratio);
  CHECK(ratio > 0.95);
  CHECK(ratio < 1.01);
  // C3D20R on the same voxels agrees with C3D8I
  o.element = FeElement::c3d20r;
  const FeResult quad = fe_compliance(p, o);
  REQUIRE(quad.ok);
  CHECK(std::abs(quad.compliance / faces.compliance - 1) < 0.03);
  // hmps's placement: the whole first voxel layer is rigid and the force acts on the last
  // layer's voxels, so the span is about L − l0
  o.element = FeElement::c3d8i;
  o.placement = FePlacement::particles;
  const FeResult parts = fe_compliance(p, o);
  REQUIRE(parts.ok);
  CHECK(parts.fixed_nodes == 50);
  const double span_ratio = parts.compliance / timoshenko(0.2 - 0.005, p.material);
  INFO("FE particles / Timoshenko(L - l0) = " << span_ratio);
  CHECK(span_ratio > 0.95);
  CHECK(span_ratio < 1.03);
  CHECK(parts.compliance < faces.compliance);
}

TEST_CASE("the CalculiX judge reports failures instead of throwing", "[studies][fe]") {
  FeProblem p = voxel_cantilever();
  FeOptions o;
  o.executable = "hmps-no-such-ccx";
  FeResult r = fe_compliance(p, o);
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("failed") != std::string::npos);
  CHECK_FALSE(fe_available("hmps-no-such-ccx"));
  p.fixed.assign(p.voxel.size(), 0);  // nothing supported
  r = fe_compliance(p, FeOptions{});
  CHECK_FALSE(r.ok);
  CHECK(r.message == "no supported node");
  p = voxel_cantilever();
  p.supports[0].region.kind = io::SelectBox::Kind::point;
  o = FeOptions{};
  o.placement = FePlacement::faces;
  r = fe_compliance(p, o);
  CHECK_FALSE(r.ok);
  CHECK(r.message.find("box regions only") != std::string::npos);
}
