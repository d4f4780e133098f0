// Bindings of the inputs: design domains and analysis cases (from files or JSON text), the
// voxelisation of a domain, and the surface of a particle set.
#include <pybind11/stl.h>

#include "geometry/surface.hpp"
#include "geometry/voxelize.hpp"
#include "io/case_format.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "python/convert.hpp"

namespace hmps::python {

namespace {

py::dict voxelize_domain(const io::Domain& d, double max_particles) {
  geometry::ParticleSet ps;
  geometry::VoxelizeStats vs;
  {
    py::gil_scoped_release nogil;
    ps = geometry::voxelize(d, &vs,
                            max_particles > 0 ? max_particles : geometry::kDefaultMaxParticles);
  }
  const double per_unit = 1 / d.unit_scale;  // domain units per metre
  py::dict r;
  r["x"] = rows_of(ps.x, per_unit);
  py::array_t<int> ijk({static_cast<py::ssize_t>(ps.size()), py::ssize_t(3)});
  auto k = ijk.mutable_unchecked<2>();
  for (int i = 0; i < ps.size(); ++i)
    for (int c = 0; c < 3; ++c) k(i, c) = ps.ijk[i][c];
  r["ijk"] = ijk;
  r["role"] = vector_of<std::uint8_t>(ps.role);
  r["fixed"] = vector_of<std::uint8_t>(ps.fixed);
  py::list loads;
  for (const Eigen::Matrix3Xd& f : ps.loads) loads.append(rows_of(f));
  r["loads"] = loads;
  py::list names;
  for (const io::LoadCase& c : d.load_cases) names.append(c.name);
  r["load_cases"] = names;
  r["l0"] = ps.l0 * per_unit;
  r["units"] = d.units;
  auto selections = [](const std::vector<geometry::VoxelizeStats::Selection>& v) {
    py::list l;
    for (const auto& s : v)
      l.append(
          py::dict(py::arg("path") = s.path, py::arg("particles") = s.particles,
                   py::arg("force_per_particle_N") = std::vector<double>{
                       s.force_per_particle[0], s.force_per_particle[1], s.force_per_particle[2]}));
    return l;
  };
  r["stats"] =
      py::dict(py::arg("design") = vs.design, py::arg("non_design") = vs.non_design,
               py::arg("void_voxels") = vs.void_voxels,
               py::arg("volume") = vs.volume * per_unit * per_unit * per_unit,
               py::arg("seconds") = vs.seconds, py::arg("supports") = selections(vs.supports),
               py::arg("loads") = selections(vs.loads), py::arg("notes") = vs.notes);
  return r;
}

py::dict surface_of(const py::array_t<double, py::array::forcecast>& particles, double l0,
                    const std::string& units, bool smooth, int smoothing_steps, double max_offset,
                    int refinement, double adaptivity, double remesh) {
  const io::LengthUnit unit = io::length_unit(units);
  if (!(l0 > 0)) throw io::InputError("l0", "must be a positive spacing");
  if (refinement < 1 || refinement > 8) throw io::InputError("refinement", "must be 1 to 8");
  if (smoothing_steps < 0 || smoothing_steps > 1000)
    throw io::InputError("smoothing_steps", "must be 0 to 1000");
  if (!(max_offset > 0 && max_offset < 0.5))
    throw io::InputError("max_offset", "must be in (0, 0.5) (units of l0)");
  if (!(adaptivity >= 0 && adaptivity <= 1))
    throw io::InputError("adaptivity", "must be in [0, 1]");
  if (!(remesh >= 0)) throw io::InputError("remesh", "must be 0 (off) or a positive edge length");
  const Eigen::Matrix3Xd x = field_of(particles, "particles", 1 / unit.per_metre);
  if (x.cols() == 0) throw io::InputError("particles", "no particle");
  if (!x.allFinite()) throw io::InputError("particles", "a coordinate is not finite");
  geometry::ExportOptions eo;
  eo.scale = unit.per_metre;
  eo.unit = unit.name;
  eo.surface.style = smooth ? geometry::SurfaceStyle::smooth : geometry::SurfaceStyle::staircase;
  eo.surface.smoothing_steps = smoothing_steps;
  eo.surface.max_offset = max_offset;
  eo.surface.refinement = refinement;
  eo.surface.adaptivity = adaptivity;
  eo.remesh_edge = remesh / unit.per_metre;
  const double l0_m = l0 / unit.per_metre;
  geometry::SurfaceExport ex;
  {
    py::gil_scoped_release nogil;
    ex = geometry::export_surface(x, l0_m, eo, {});
  }
  return mesh_dict(ex.mesh, ex.ok(),
                   to_python(geometry::mesh_report_json(ex, l0_m, eo.surface, unit)));
}

}  // namespace

void bind_inputs(py::module_& m) {
  py::class_<io::Domain>(m, "Domain", "A validated design domain (lengths in metres inside).")
      .def_readonly("name", &io::Domain::name)
      .def_readonly("units", &io::Domain::units, "the length unit of the file, \"m\" or \"mm\"")
      .def_property_readonly(
          "l0", [](const io::Domain& d) { return d.l0 / d.unit_scale; },
          "particle spacing [domain units]")
      .def_property_readonly(
          "file", [](const io::Domain& d) { return d.file.string(); },
          "the file it came from (for a dict: where relative STL paths resolve)")
      .def_property_readonly(
          "document", [](const io::Domain& d) { return to_python(d.document); },
          "the JSON document as read")
      .def_property_readonly("load_cases",
                             [](const io::Domain& d) {
                               std::vector<std::string> n;
                               for (const auto& c : d.load_cases) n.push_back(c.name);
                               return n;
                             })
      .def("__repr__", [](const io::Domain& d) {
        return "<hmps.Domain '" + d.name + "', l0 " + std::to_string(d.l0 / d.unit_scale) + " " +
               d.units + ", " + std::to_string(d.bodies.size()) + " bodies>";
      });
  m.def(
      "load_domain_file", [](const std::string& file) { return io::load_domain(file); },
      py::arg("file"), "Reads and validates a design-domain JSON file.");
  m.def(
      "parse_domain",
      [](const std::string& text, const std::string& file) {
        return io::parse_domain(io::parse_json_text(text, "the domain dict"), file);
      },
      py::arg("text"), py::arg("file"),
      "Validates a design domain given as JSON text; `file` stands for its file.");

  py::class_<io::AnalysisCase>(m, "AnalysisCase", "A validated analysis case (SI units).")
      .def_readonly("name", &io::AnalysisCase::name)
      .def_readonly("l0", &io::AnalysisCase::l0, "particle spacing [m]")
      .def_property_readonly("file", [](const io::AnalysisCase& c) { return c.file.string(); })
      .def("__repr__", [](const io::AnalysisCase& c) {
        return "<hmps.AnalysisCase '" + c.name + "', l0 " + std::to_string(c.l0) + " m>";
      });
  m.def(
      "load_case_file", [](const std::string& file) { return io::load_case(file); },
      py::arg("file"), "Reads and validates an analysis-case JSON file.");
  m.def(
      "parse_case",
      [](const std::string& text, const std::string& file) {
        return io::parse_case(io::parse_json_text(text, "the case dict"), file);
      },
      py::arg("text"), py::arg("file"), "Validates an analysis case given as JSON text.");

  m.def("voxelize", &voxelize_domain, py::arg("domain"), py::arg("max_particles") = 0.0,
        "The particles of a domain: a dict of arrays (x and l0 in the domain's units).");
  m.def("surface", &surface_of, py::arg("particles"), py::arg("l0"), py::arg("units") = "m",
        py::arg("smooth") = true, py::arg("smoothing_steps") = 16, py::arg("max_offset") = 0.4,
        py::arg("refinement") = 3, py::arg("adaptivity") = 0.0, py::arg("remesh") = 0.0,
        "The checked surface of particles (cubes of side l0 at the centres), as form.stl.");
}

}  // namespace hmps::python
