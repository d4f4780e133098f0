// VTU files in the domain's length unit: points and length fields scaled, the unit stated as
// field data and read back; a broken unit is refused.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "io/output.hpp"

using namespace hmps::io;

namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& content) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

}  // namespace

TEST_CASE("a VTU in millimetres holds points and displacements in mm and says so", "[output]") {
  Eigen::Matrix3Xd x(3, 2);
  x << 0.1, 0.2, 0.0, 0.05, 1.0, 2.0;
  Eigen::Matrix3Xd u = 1e-3 * x;
  Eigen::VectorXd s(2);
  s << 3e6, 4e6;  // a stress [Pa]: not a length, not scaled
  const std::string text = vtu_points(
      x, {{"displacement", 3, u.data(), true}, {"von_mises", 1, s.data()}}, length_unit("mm"));
  const auto file = write_temp("hmps_test_units_mm.vtu", text);
  const VtuPoints d = read_vtu_points(file, "displacement");
  REQUIRE(d.metres_per_unit == Approx(1e-3));
  REQUIRE((d.points - 1e3 * x).norm() < 1e-12);
  REQUIRE((d.array - 1e3 * u).norm() < 1e-12);
  REQUIRE((read_vtu_points(file, "von_mises").array.transpose() - s).norm() == 0);
  // metres by default
  const auto fm = write_temp("hmps_test_units_m.vtu", vtu_points(x, {}));
  const VtuPoints m = read_vtu_points(fm);
  REQUIRE(m.metres_per_unit == 1.0);
  REQUIRE((m.points - x).norm() == 0);
  // a unit that is not a number is refused with the reason
  std::string broken = text;
  broken.replace(broken.find(">0.001<"), 7, ">abc<");
  const auto fb = write_temp("hmps_test_units_bad.vtu", broken);
  REQUIRE_THROWS_WITH(read_vtu_points(fb), Catch::Contains("metres_per_unit"));
  REQUIRE_THROWS_AS(length_unit("inch"), std::invalid_argument);
  for (const auto& f : {file, fm, fb}) std::filesystem::remove(f);
}
