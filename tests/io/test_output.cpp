// VTU files in the domain's length unit: points and length fields scaled, the unit stated as
// field data and read back; a broken unit is refused.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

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

TEST_CASE("a streamed VTU reads back as written, across its chunks", "[output]") {
  // more points than one chunk of the streaming writer (8,192 values), in mm
  const int n = 20001;
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Random(3, n);
  Eigen::Matrix3Xd u = 1e-3 * Eigen::Matrix3Xd::Random(3, n);
  Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(n, 0, 1e6);
  const std::vector<VtuField> fields{{"displacement", 3, u.data(), true},
                                     {"von_mises", 1, s.data()}};
  const auto file = std::filesystem::temp_directory_path() / "hmps_test_streamed.vtu";
  write_vtu_points(file, x, fields, length_unit("mm"));
  const VtuPoints d = read_vtu_points(file, "displacement");
  REQUIRE(d.points.cols() == n);
  // to round-off only (-march=native fuses the product into the difference)
  REQUIRE((d.points - 1e3 * x).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE((d.array - 1e3 * u).cwiseAbs().maxCoeff() < 1e-15);
  REQUIRE((read_vtu_points(file, "von_mises").array.transpose() - s).norm() == 0);
  // several arrays in one pass, a name asked for twice, an absent one empty
  const VtuPoints several = read_vtu_points(
      file, std::vector<std::string>{"von_mises", "displacement", "none", "von_mises"});
  REQUIRE(several.arrays.size() == 4);
  REQUIRE((several.arrays[0].transpose() - s).norm() == 0);
  REQUIRE(several.arrays[1] == d.array);
  REQUIRE(several.arrays[2].size() == 0);
  REQUIRE(several.arrays[3] == several.arrays[0]);
  REQUIRE(several.array == several.arrays[0]);
  // the same bytes as the file held in memory
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes == vtu_points(x, fields, length_unit("mm")));
  std::filesystem::remove(file);
}

TEST_CASE("an AtomicFile appears whole on commit and not at all without it", "[output]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "hmps_test_atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "big.bin";
  // 3.5 MiB in pieces of odd sizes, across the 1 MiB buffer
  std::string expect;
  {
    AtomicFile f(file);
    for (int k = 0; k < 700; ++k) {
      const std::string piece(5243 + k % 7, static_cast<char>('a' + k % 26));
      f.write(piece.data(), piece.size());
      expect += piece;
    }
    REQUIRE_FALSE(fs::exists(file));
    f.commit();
  }
  std::ifstream in(file, std::ios::binary);
  const std::string got((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(got == expect);
  // abandoned (an exception between writes): no file, no temporary left behind
  {
    AtomicFile f(dir / "abandoned.bin");
    f.write("x", 1);
  }
  REQUIRE(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  // a folder that does not exist: the error names the file
  REQUIRE_THROWS_WITH(AtomicFile(dir / "no" / "such.bin"), Catch::Contains("such.bin"));
  fs::remove_all(dir);
}
