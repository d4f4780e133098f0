// Bindings of the runs: an analysis, a linearised buckling analysis, a form finding. Each
// releases the GIL while it computes; Python callbacks take it back (Callbacks).
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>

#include "analysis/analysis.hpp"
#include "formfinding/formfind.hpp"
#include "formfinding/report.hpp"
#include "formfinding/settings.hpp"
#include "geometry/surface.hpp"
#include "io/output.hpp"
#include "python/convert.hpp"
#include "solver/buckling.hpp"

namespace hmps::python {

namespace {

namespace fs = std::filesystem;

double limit_of(double max_particles) {
  return max_particles > 0 ? max_particles : solver::default_particle_limit();
}

py::dict step_dict(const solver::StepInfo& s) {
  return py::dict(py::arg("step") = s.step, py::arg("time") = s.time,
                  py::arg("load_scale") = s.load_scale, py::arg("kinetic") = s.kinetic,
                  py::arg("elastic") = s.elastic, py::arg("external_work") = s.external_work,
                  py::arg("residual") = s.residual, py::arg("kinetic_ratio") = s.kinetic_ratio,
                  py::arg("min_det") = s.min_det);
}

// a callback's answer: only an explicit False stops
bool goes_on(const py::object& answer) { return !(answer.is(py::bool_(false))); }

// (n, 3, 3) from column-major 3×3 tensors (9×n)
py::array_t<double> tensors_of(const solver::TensorField& t) {
  py::array_t<double> a({static_cast<py::ssize_t>(t.cols()), py::ssize_t(3), py::ssize_t(3)});
  auto r = a.mutable_unchecked<3>();
  for (Eigen::Index i = 0; i < t.cols(); ++i)
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) r(i, row, col) = t(3 * col + row, i);
  return a;
}

analysis::PreparedCase prepared(io::AnalysisCase spec, double max_particles, bool newton) {
  if (newton) spec.solver.strategy = solver::Strategy::newton;  // no time step needed
  py::gil_scoped_release nogil;
  return analysis::prepare_case(spec, limit_of(max_particles));
}

py::dict analyze(const io::AnalysisCase& spec, int threads, double max_particles,
                 const py::object& progress, const std::string& out) {
  const analysis::PreparedCase pc = prepared(spec, max_particles, false);
  analysis::RunOptions ro;
  ro.threads = threads;
  ro.keep_history = true;
  ro.keep_fields = true;
  ro.out_dir = out;
  const bool existed = !out.empty() && fs::exists(out);
  if (!out.empty())
    if (const std::string err = io::prepare_output_dir(out); !err.empty())
      throw io::InputError("out", err);
  Callbacks cb;
  ro.on_step = [&](const solver::StepInfo& info) {
    return cb.call([&] { return progress.is_none() || goes_on(progress(step_dict(info))); });
  };
  analysis::AnalysisResult r;
  try {
    py::gil_scoped_release nogil;
    r = analysis::run_analysis(pc, ro);
  } catch (...) {
    if (!out.empty() && !existed) fs::remove_all(out);
    throw;
  }
  cb.rethrow();
  py::dict d;
  d["name"] = pc.spec.name;
  d["stop"] = analysis::stop_name(r.solve.stop);
  d["message"] = r.solve.message;
  d["steps"] = r.solve.last.step;
  d["particles"] = pc.cm.model.n;
  d["l0"] = pc.cm.model.l0;
  d["positions"] = rows_of(r.positions);
  d["displacement"] = rows_of(r.displacement);
  d["von_mises"] = vector_of<double>(r.von_mises);
  d["stress"] = tensors_of(r.stress);
  d["det_F"] = vector_of<double>(r.det_F);
  d["compliance"] = r.compliance;
  py::dict probes;
  for (size_t k = 0; k < r.probes.size(); ++k) probes[py::str(r.probe_names[k])] = r.probes[k];
  d["probes"] = probes;
  // the history as arrays, one per column (csv's columns)
  py::dict h;
  auto column = [&](const char* name, auto get) {
    std::vector<double> v;
    for (const analysis::HistoryRow& row : r.history) v.push_back(get(row));
    h[name] = vector_of<double>(v);
  };
  column("step", [](const auto& row) { return double(row.info.step); });
  column("time", [](const auto& row) { return row.info.time; });
  column("load_scale", [](const auto& row) { return row.info.load_scale; });
  column("kinetic", [](const auto& row) { return row.info.kinetic; });
  column("elastic", [](const auto& row) { return row.info.elastic; });
  column("external_work", [](const auto& row) { return row.info.external_work; });
  column("residual", [](const auto& row) { return row.info.residual; });
  column("kinetic_ratio", [](const auto& row) { return row.info.kinetic_ratio; });
  column("min_det", [](const auto& row) { return row.info.min_det; });
  for (size_t k = 0; k < r.probe_names.size(); ++k)
    column(r.probe_names[k].c_str(), [k](const auto& row) { return row.probes[k]; });
  d["history"] = h;
  d["wall_s"] = r.wall_s;
  d["threads"] = r.threads;
  d["cg_iterations"] = r.cg_iterations;
  return d;
}

py::dict buckle(const io::AnalysisCase& spec, int modes, int threads, double max_particles,
                const py::object& progress) {
  if (modes < 1 || modes > 50) throw io::InputError("modes", "must be 1 to 50");
  const analysis::PreparedCase pc = prepared(spec, max_particles, true);
  const solver::Model& m = pc.cm.model;
  solver::BucklingOptions bo;
  bo.modes = modes;
  Callbacks cb;
  bo.progress = [&](int done, int total, long cg) {
    cb.call([&] {
      if (!progress.is_none()) progress(done, total, cg);
      return true;
    });
  };
  solver::BucklingResult br;
  {
    ThreadScope scope(threads);
    py::gil_scoped_release nogil;
    br = solver::linear_buckling(m, bo);
  }
  cb.rethrow();
  py::dict d;
  d["ok"] = br.ok;
  d["message"] = br.message;
  d["compressed"] = br.compressed;
  d["compression_ratio"] = br.compression_ratio;
  d["load_factors"] = vector_of<double>(br.load_factors);
  const double reference = m.load.rowwise().sum().norm();
  d["reference_load_N"] = reference;
  std::vector<double> critical;
  for (double l : br.load_factors) critical.push_back(l * reference);
  d["critical_loads_N"] = vector_of<double>(critical);
  py::array_t<double> phi(
      {static_cast<py::ssize_t>(br.modes.size()), py::ssize_t(m.n), py::ssize_t(3)});
  auto pr = phi.mutable_unchecked<3>();
  for (size_t k = 0; k < br.modes.size(); ++k)
    for (int i = 0; i < m.n; ++i)
      for (int c = 0; c < 3; ++c) pr(k, i, c) = br.modes[k](c, i);
  d["modes"] = phi;
  d["indicator"] = vector_of<double>(br.indicator);
  d["positions"] = rows_of(m.X);
  d["prebuckling"] = rows_of(br.prebuckling);
  d["cg_iterations"] = br.cg_iterations;
  return d;
}

py::dict history_dict(const std::vector<formfinding::IterationRecord>& hist, int cases) {
  py::dict h;
  auto column = [&](const char* name, auto get) {
    std::vector<double> v;
    for (const auto& r : hist) v.push_back(get(r));
    h[name] = vector_of<double>(v);
  };
  column("iteration", [](const auto& r) { return double(r.iteration); });
  column("objective", [](const auto& r) { return r.objective; });
  column("volume_fraction", [](const auto& r) { return r.volume_fraction; });
  column("particles", [](const auto& r) { return double(r.particles); });
  column("removed", [](const auto& r) { return double(r.removed); });
  column("added", [](const auto& r) { return double(r.added); });
  column("cleaned", [](const auto& r) { return double(r.cleaned); });
  column("newton", [](const auto& r) { return double(r.newton); });
  column("cg", [](const auto& r) { return double(r.cg); });
  column("linear", [](const auto& r) { return double(r.linear); });
  column("nonlinearity", [](const auto& r) { return r.nonlinearity; });
  column("buckling_factor", [](const auto& r) { return r.buckling_factor; });
  column("build_s", [](const auto& r) { return r.build_s; });
  column("solve_s", [](const auto& r) { return r.solve_s; });
  column("update_s", [](const auto& r) { return r.update_s; });
  column("io_s", [](const auto& r) { return r.io_s; });
  column("rechecks", [](const auto& r) { return double(r.rechecks); });
  py::array_t<double> c({static_cast<py::ssize_t>(hist.size()), py::ssize_t(cases)});
  auto cr = c.mutable_unchecked<2>();
  for (size_t k = 0; k < hist.size(); ++k)
    for (int j = 0; j < cases; ++j)
      cr(k, j) = j < static_cast<int>(hist[k].compliance.size()) ? hist[k].compliance[j] : NAN;
  h["compliance"] = c;
  return h;
}

py::dict iteration_dict(const formfinding::IterationRecord& r) {
  return py::dict(py::arg("iteration") = r.iteration, py::arg("objective") = r.objective,
                  py::arg("compliance") = r.compliance,
                  py::arg("volume_fraction") = r.volume_fraction,
                  py::arg("particles") = r.particles, py::arg("removed") = r.removed,
                  py::arg("added") = r.added, py::arg("cleaned") = r.cleaned, py::arg("cg") = r.cg,
                  py::arg("linear") = r.linear, py::arg("buckling_factor") = r.buckling_factor,
                  py::arg("seconds") = r.build_s + r.solve_s + r.update_s + r.io_s);
}

py::dict formfind(const io::Domain& d, const std::string& out, bool resume, int threads, bool whole,
                  bool rebuild_all, double max_particles, bool verbose,
                  const py::object& callback) {
  using namespace formfinding;
  FormFindOptions o;
  o.out_dir = out;
  o.resume = resume;
  o.progress = verbose;
  o.mirror = !whole;
  o.incremental = !rebuild_all;
  o.max_particles = max_particles;
  if (resume && out.empty()) throw io::InputError("out", "resume needs the run's folder");
  const Settings settings = read_settings(d);
  const double per_unit = 1 / d.unit_scale;  // domain units per metre
  Callbacks cb;
  o.on_iteration = [&](const IterationRecord& rec, const Sites& s,
                       const std::vector<std::uint8_t>& solid) {
    return cb.call([&] {
      if (callback.is_none()) return true;
      long n = 0;
      for (auto v : solid) n += v;
      Eigen::Matrix3Xd x(3, n);
      for (int i = 0, p = 0; i < s.n; ++i)
        if (solid[i]) x.col(p++) = s.x.col(i);
      return goes_on(callback(iteration_dict(rec), rows_of(x, per_unit)));
    });
  };
  FormFindResult r;
  ReportResult rep;
  geometry::SurfaceExport ex;
  bool have_report = false, have_surface = false;
  {
    ThreadScope scope(threads);
    py::gil_scoped_release nogil;
    if (!out.empty()) clean_output_dir(out, resume);
    r = form_find(d, settings, o);
    const bool finished = r.status == Status::converged || r.status == Status::stationary ||
                          r.status == Status::max_iterations;
    if (!out.empty() && r.status != Status::interrupted) {
      rep = write_report(d, r, out);  // what `hmps formfind` leaves, the same files
      have_report = true;
    } else if (finished) {
      geometry::ExportOptions eo;
      eo.scale = per_unit;
      eo.unit = d.units;
      if (!settings.smooth_surface) eo.surface.style = geometry::SurfaceStyle::staircase;
      ex = geometry::export_surface(r.particles, r.sites->l0, eo, {});
      have_surface = true;
    }
  }
  cb.rethrow();
  py::dict res;
  res["name"] = d.name;
  res["status"] = status_name(r.status);
  res["message"] = r.message;
  res["iterations"] = r.history.size();
  res["wall_s"] = r.wall_s;
  res["units"] = d.units;
  res["history"] = history_dict(r.history, static_cast<int>(d.load_cases.size()));
  py::list cases;
  for (const auto& c : d.load_cases) cases.append(c.name);
  res["load_cases"] = cases;
  res["particles"] = rows_of(r.particles, per_unit);
  res["solid"] = vector_of<std::uint8_t>(r.solid);
  if (r.sites) {
    res["sites"] = rows_of(r.sites->x, per_unit);
    res["l0"] = r.sites->l0 * per_unit;
  }
  res["objective"] = py::dict(py::arg("full_domain") = r.solid_objective,
                              py::arg("uniform_thinning") = r.baseline_objective,
                              py::arg("form") = r.final_objective);
  res["buckling_load_factor"] =
      r.final_buckling_factor >= 0 ? py::object(py::float_(r.final_buckling_factor)) : py::none();
  res["mirrored"] = r.mirrored;
  res["solved_particles"] = r.solved_particles;
  res["linear"] = r.linear;
  res["surface"] = py::none();
  res["summary"] = py::none();
  res["report_ok"] = py::none();
  res["report_message"] = "";
  if (have_report) {
    res["summary"] = to_python(rep.summary);
    res["report_ok"] = rep.ok;
    res["report_message"] = rep.message;
    if (rep.summary.contains("mesh"))
      res["surface"] = mesh_dict(rep.surface, rep.summary["mesh"].value("written", false),
                                 to_python(rep.summary["mesh"]));
  } else if (have_surface) {
    const io::LengthUnit unit = io::length_unit(d.units);
    geometry::SurfaceOptions so;
    if (!settings.smooth_surface) so.style = geometry::SurfaceStyle::staircase;
    res["surface"] = mesh_dict(ex.mesh, ex.ok(),
                               to_python(geometry::mesh_report_json(ex, r.sites->l0, so, unit)));
  }
  return res;
}

}  // namespace

void bind_runs(py::module_& m) {
  m.def("analyze", &analyze, py::arg("case"), py::arg("threads") = 0,
        py::arg("max_particles") = 0.0, py::arg("progress") = py::none(), py::arg("out") = "",
        "Runs an analysis case; a dict of arrays (SI units).");
  m.def("buckle", &buckle, py::arg("case"), py::arg("modes") = 3, py::arg("threads") = 0,
        py::arg("max_particles") = 0.0, py::arg("progress") = py::none(),
        "Linearised buckling of an analysis case: load factors and modes.");
  m.def("formfind", &formfind, py::arg("domain"), py::arg("out") = "", py::arg("resume") = false,
        py::arg("threads") = 0, py::arg("whole") = false, py::arg("rebuild_all") = false,
        py::arg("max_particles") = 0.0, py::arg("verbose") = false,
        py::arg("callback") = py::none(),
        "Form finding of a domain; with `out`, the files of `hmps formfind` too.");
}

}  // namespace hmps::python
