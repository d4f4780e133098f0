// `hmps picture FRAME.vtu --out PICTURE.png [--field von_mises] [--view iso]`: a headless
// picture of a particle field from any VTU that hmps writes (analysis frames, form-finding frames,
// modes) as shaded cubes from a view, or as flat squares along an axis; or a shaded STL.
#include "io/picture.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "geometry/stl.hpp"
#include "io/output.hpp"
#include "io/render.hpp"

namespace hmps::app {

namespace {

bool is_stl(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".stl";
}

// the picture's folder exists and is writable: "" or the reason
std::string output_folder_problem(const std::string& out_file) {
  const std::filesystem::path dir = std::filesystem::path(out_file).parent_path();
  return io::prepare_output_dir(dir.empty() ? "." : dir.string());
}

int stl_picture(const PictureArgs& a) {
  if (a.view.size() == 1) {
    std::fprintf(stderr,
                 "hmps picture: --view %s is for particle files; an STL takes iso, side, "
                 "plan or front\n",
                 a.view.c_str());
    return 2;
  }
  geometry::TriangleMesh m;
  try {
    m = geometry::read_stl(a.vtu_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps picture: %s\n", e.what());
    return 2;
  }
  if (const std::string err = output_folder_problem(a.out_file); !err.empty()) {
    std::fprintf(stderr, "hmps picture: %s\n", err.c_str());
    return 2;
  }
  io::RenderOptions ro;
  ro.width = a.width;
  ro.view = io::view_from_name(a.view);
  try {
    io::write_file_atomic(a.out_file,
                          io::encode_png(io::surface_picture(m.vertices, m.triangles, ro)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps picture: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "hmps picture: %s, %zu triangles, view %s -> %s\n", a.vtu_file.c_str(),
               m.triangles.size(), a.view.c_str(), a.out_file.c_str());
  return 0;
}

}  // namespace

int run_picture(const PictureArgs& a) {
  if (is_stl(a.vtu_file)) return stl_picture(a);
  io::VtuPoints v;
  try {
    v = io::read_vtu_points(a.vtu_file, std::vector<std::string>{a.field, "displacement"});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps picture: %s: %s\n", a.vtu_file.c_str(), e.what());
    return 2;
  }
  if (v.array.size() == 0) {
    std::fprintf(stderr, "hmps picture: %s has no point array \"%s\"\n", a.vtu_file.c_str(),
                 a.field.c_str());
    return 2;
  }
  // a vector or tensor field is shown by its magnitude
  Eigen::VectorXd value = v.array.colwise().norm().transpose();
  if (v.array.rows() == 1) value = v.array.row(0).transpose();
  // a frame holds deformed positions: its lattice is that of the reference positions
  Eigen::Matrix3Xd lattice = v.points;
  const Eigen::MatrixXd& u = v.arrays[1];
  if (u.rows() == 3 && u.cols() == lattice.cols()) lattice -= u;
  double size = io::lattice_spacing(lattice);
  if (!std::isfinite(size)) size = 1;  // one particle, or all on one site
  if (const std::string err = output_folder_problem(a.out_file); !err.empty()) {
    std::fprintf(stderr, "hmps picture: %s\n", err.c_str());
    return 2;
  }
  try {
    io::Image im;
    if (a.view == "x" || a.view == "y" || a.view == "z") {  // flat squares along an axis
      io::PictureOptions po;
      po.width = a.width;
      po.view_axis = a.view[0] - 'x';
      im = io::particle_picture(v.points, value, size, po);
    } else {  // shaded cubes
      io::CubesOptions co;
      co.render.width = a.width;
      co.render.view = io::view_from_name(a.view);
      im = io::particle_cubes_picture(v.points, value, size, co, &lattice);
    }
    io::write_file_atomic(a.out_file, io::encode_png(im));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps picture: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "hmps picture: %s (%s from %.4g to %.4g), %lld particles of size %.4g, "
               "view %s -> %s\n",
               a.field.c_str(), v.array.rows() == 1 ? "value" : "magnitude", value.minCoeff(),
               value.maxCoeff(), static_cast<long long>(v.points.cols()), size, a.view.c_str(),
               a.out_file.c_str());
  return 0;
}

}  // namespace hmps::app
