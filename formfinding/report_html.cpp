#include "report_html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>

#include "io/output.hpp"

// three.js and its OrbitControls, inlined from Debian's libjs-three at build time
#ifdef HMPS_THREE_JS
__asm__(
    ".section .rodata\n"
    ".global hmps_three_js\nhmps_three_js:\n.incbin \"" HMPS_THREE_JS
    "\"\n.byte 10\n"
    ".incbin \"" HMPS_ORBIT_JS
    "\"\n.byte 0\n"
    ".previous\n");
extern "C" const char hmps_three_js[];
#endif

namespace hmps::formfinding {

namespace {

using nlohmann::json;

std::string base64(const void* data, size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const std::uint8_t*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const std::uint32_t v = std::uint32_t(b[i]) << 16 |
                            (i + 1 < n ? std::uint32_t(b[i + 1]) << 8 : 0) |
                            (i + 2 < n ? b[i + 2] : 0);
    out += k[v >> 18 & 63];
    out += k[v >> 12 & 63];
    out += i + 1 < n ? k[v >> 6 & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}

template <class T>
std::string base64_of(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

std::string number(const json& v, int digits = 4) {
  if (!v.is_number())
    return v.is_string() ? io::xml_escape(v.get<std::string>()) : io::xml_escape(v.dump());
  std::ostringstream os;
  os.precision(digits);
  os << v.get<double>();
  return os.str();
}

// a two-column table of the keys of `obj` that exist
std::string table(const json& obj, const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string t = "<table>";
  for (const auto& [key, label] : rows)
    if (obj.is_object() && obj.contains(key))
      t += "<tr><th>" + io::xml_escape(label) + "</th><td>" + number(obj[key]) + "</td></tr>";
  return t + "</table>";
}

std::vector<float> flat(const Eigen::Matrix3Xd& p) {
  std::vector<float> f;
  f.reserve(size_t(p.size()));
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    for (int a = 0; a < 3; ++a) f.push_back(float(p(a, i)));
  return f;
}

// the viewer: decodes the arrays, draws the form, the glyphs and a colour bar, and reports
// whether it drew (data-drawn pixels, errors) for the browser test
const char* kViewer = R"JS(
(function () {
  const errors = [];
  window.addEventListener('error', e => { errors.push(String(e.message)); report(); });
  function report(drawn) {
    const el = document.getElementById('status');
    el.dataset.errors = errors.length;
    if (drawn !== undefined) el.dataset.drawn = drawn;
    el.textContent = errors.length ? 'viewer errors: ' + errors.join('; ') : '';
  }
  function decode(b64, Type) {
    const s = atob(b64), b = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) b[i] = s.charCodeAt(i);
    return new Type(b.buffer);
  }
  const D = window.HMPS_DATA;
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setSize(view.clientWidth, view.clientHeight);
  renderer.setClearColor(0xffffff);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x555555, 0.75));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(1, -1.5, 2);
  scene.add(sun);
  // the form
  const geo = new THREE.BufferGeometry();
  const pos = decode(D.positions, Float32Array);
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setIndex(new THREE.BufferAttribute(decode(D.indices, Uint32Array), 1));
  geo.computeVertexNormals();
  const vm = D.von_mises ? decode(D.von_mises, Float32Array) : null;
  const plain = new Float32Array(pos.length).fill(0.8);
  const colours = new Float32Array(pos.length);
  const stops = [[68,1,84],[72,40,120],[62,74,137],[49,104,142],[38,130,142],[31,158,137],
                 [53,183,121],[109,205,89],[253,231,37]];
  let lo = Infinity, hi = -Infinity;
  if (vm) for (const v of vm) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  for (let i = 0; vm && i < vm.length; ++i) {
    const t = Math.min(1, Math.max(0, (vm[i] - lo) / Math.max(hi - lo, 1e-30))) * 8;
    const k = Math.min(7, Math.floor(t)), f = t - k;
    for (let c = 0; c < 3; ++c)
      colours[3 * i + c] = (stops[k][c] * (1 - f) + stops[k + 1][c] * f) / 255;
  }
  geo.setAttribute('color', new THREE.BufferAttribute(vm ? colours : plain, 3));
  const form = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({vertexColors: true}));
  scene.add(form);
  geo.computeBoundingBox();
  const box = geo.boundingBox, size = new THREE.Vector3(), centre = new THREE.Vector3();
  box.getSize(size); box.getCenter(centre);
  const diag = size.length();
  // glyphs: supported particles (blue), loaded particles (red) and an arrow per load case
  function points(b64, colour) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(decode(b64, Float32Array), 3));
    // drawn over the form: supported and loaded particles lie l0/2 inside its surface
    const pts = new THREE.Points(g, new THREE.PointsMaterial({color: colour, size: D.l0 * 0.5,
                                                              depthTest: false}));
    pts.renderOrder = 1;
    return pts;
  }
  const glyphs = new THREE.Group();
  if (D.supported) glyphs.add(points(D.supported, 0x1f5fd0));
  for (const L of D.loads) {
    glyphs.add(points(L.points, 0xd0301f));
    const f = new THREE.Vector3(L.force[0], L.force[1], L.force[2]);
    if (f.length() > 0) {
      // from the loaded particles' centroid along the total force
      const at = new THREE.Vector3(L.centroid[0], L.centroid[1], L.centroid[2]);
      const len = 0.2 * diag;
      glyphs.add(new THREE.ArrowHelper(f.clone().normalize(), at, len, 0xd0301f, 0.3 * len,
                                       0.15 * len));
    }
  }
  scene.add(glyphs);
  // camera: z up, from the front right above
  const camera = new THREE.PerspectiveCamera(35, view.clientWidth / view.clientHeight,
                                             diag / 100, diag * 100);
  camera.up.set(0, 0, 1);
  camera.position.copy(centre).add(new THREE.Vector3(0.6, -1.1, 0.7).multiplyScalar(diag));
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  function draw() { renderer.render(scene, camera); }
  controls.addEventListener('change', draw);
  document.getElementById('colour').addEventListener('change', e => {
    geo.setAttribute('color', new THREE.BufferAttribute(
        e.target.value === 'von_mises' && vm ? colours : plain, 3));
    document.getElementById('bar').style.visibility =
        e.target.value === 'von_mises' && vm ? 'visible' : 'hidden';
    draw();
  });
  document.getElementById('glyphs').addEventListener('change', e => {
    glyphs.visible = e.target.checked; draw();
  });
  if (vm) document.getElementById('range').textContent =
      lo.toPrecision(3) + ' Pa … ' + hi.toPrecision(3) + ' Pa';
  else document.getElementById('bar').style.visibility = 'hidden';
  draw();
  // for the browser test: how many pixels differ from the white background
  const gl = renderer.getContext(), w = renderer.domElement.width, h = renderer.domElement.height;
  const px = new Uint8Array(4 * w * h);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let drawn = 0;
  for (let i = 0; i < px.length; i += 4) if (px[i] < 250 || px[i + 1] < 250 || px[i + 2] < 250) ++drawn;
  report(drawn);
})();
)JS";

const char* kStyle = R"CSS(
body { font: 14px/1.4 system-ui, sans-serif; margin: 0 auto; max-width: 1100px; padding: 1em; color: #222; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.15em; margin-top: 1.5em; }
#view { width: 100%; height: 560px; border: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; } th, td { padding: 2px 10px; border-bottom: 1px solid #eee; text-align: left; }
th { font-weight: 600; } .note { color: #666; } img { max-width: 32%; }
#bar { display: inline-block; width: 200px; height: 12px; vertical-align: middle;
  background: linear-gradient(to right, #440154, #3b528b, #21918c, #5ec962, #fde725); }
)CSS";

}  // namespace

bool report_has_3d() {
#ifdef HMPS_THREE_JS
  return true;
#else
  return false;
#endif
}

std::string report_html(const HtmlReport& r) {
  const json& s = r.summary;
  const std::string unit = s.value("units", "m");
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>hmps: "
    << io::xml_escape(s.value("name", "form")) << "</title>\n<style>" << kStyle
    << "</style></head><body>\n";
  // the message of a converged or stationary run begins with its status already
  const std::string status = s.value("status", ""), message = s.value("message", "");
  h << "<h1>" << io::xml_escape(s.value("name", "form")) << "</h1>\n<p class=\"note\">"
    << io::xml_escape(message.rfind(status, 0) == 0 ? message : status + ": " + message)
    << "</p>\n";
  // the 3-D view
  h << "<div id=\"status\" data-drawn=\"0\" data-errors=\"0\"></div>\n";
  if (report_has_3d()) {
    h << "<p>Colour <select id=\"colour\"><option value=\"von_mises\">von Mises (re-analysis, "
         "load case 0)</option><option value=\"plain\">plain</option></select> "
         "<span id=\"bar\"></span> <span id=\"range\"></span> "
         "<label><input type=\"checkbox\" id=\"glyphs\" checked> supports (blue) and loads "
         "(red)</label> <span class=\"note\">drag to turn, scroll to zoom, right-drag to "
         "pan; lengths in "
      << io::xml_escape(unit) << "</span></p>\n<div id=\"view\"></div>\n";
  } else {
    h << "<p class=\"note\">three.js was not found when hmps was built (Debian's libjs-three): "
         "the shaded pictures only.</p>\n";
  }
  h << "<p>";
  for (const auto& [view, png] : r.pictures)
    h << "<img alt=\"" << io::xml_escape(view) << "\" src=\"data:image/png;base64,"
      << base64(png.data(), png.size()) << "\">";
  h << "</p>\n";
  // numbers
  const json& obj = s.value("objective", json::object());
  h << "<h2>Result</h2>"
    << table(s, {{"particles", "particles"},
                 {"l0", "l0 [" + unit + "]"},
                 {"volume_fraction", "volume fraction"},
                 {"target_volume_fraction", "target volume fraction"},
                 {"iterations", "iterations"},
                 {"buckling_load_factor", "buckling load factor λ1"},
                 {"wall_s", "wall time [s]"}});
  h << table(obj, {{"form", "compliance of the form [J]"},
                   {"full_domain", "compliance of the full domain [J]"},
                   {"uniform_thinning", "compliance of the uniform thinning [J]"},
                   {"form_over_uniform_thinning", "form / uniform thinning"},
                   {"inner_analysis", "inner analysis"}});
  h << "<h2>Load cases and re-analysis</h2><table><tr><th>load case</th><th>optimiser's "
       "compliance [J]</th><th>re-analysed [J]</th><th>difference</th><th>stop</th></tr>";
  for (const json& row : s.value("reanalysis", json::array()))
    h << "<tr><td>" << number(row.value("load_case", json(""))) << "</td><td>"
      << number(row.value("optimiser_compliance", json(""))) << "</td><td>"
      << number(row.value("reanalysed_compliance", json(""))) << "</td><td>"
      << number(row.value("relative_difference", json(""))) << "</td><td>"
      << number(row.value("stop", json(""))) << "</td></tr>";
  h << "</table>\n";
  h << "<h2>History</h2>\n" << r.history_svg << "\n";
  h << "<h2>Surface</h2>"
    << table(s.value("mesh", json::object()), {{"style", "style"},
                                               {"triangles", "triangles"},
                                               {"closed", "closed"},
                                               {"manifold", "manifold"},
                                               {"self_intersecting", "self-intersecting"},
                                               {"shells", "shells"},
                                               {"genus", "genus"},
                                               {"volume_error", "volume change"},
                                               {"max_offset_l0", "largest offset [l0]"},
                                               {"particles_outside", "particle centres outside"}});
  h << "<h2>Time split [s]</h2>"
    << table(s.value("time_split_s", json::object()), {{"model_build", "model build"},
                                                       {"inner_solves", "inner solves"},
                                                       {"sensitivity_update", "sensitivity update"},
                                                       {"output", "output"}});
  // data and viewer
  if (report_has_3d()) {
    std::vector<float> pos;
    std::vector<std::uint32_t> idx;
    pos.reserve(r.vertices.size() * 3);
    for (const auto& v : r.vertices)
      for (int a = 0; a < 3; ++a) pos.push_back(float(v[a]));
    for (const auto& t : r.triangles)
      for (int k = 0; k < 3; ++k) idx.push_back(std::uint32_t(t[k]));
    json data = {{"positions", base64_of(pos)},
                 {"indices", base64_of(idx)},
                 {"l0", s.value("l0", 1.0)},
                 {"loads", json::array()}};
    if (r.von_mises.size() == r.vertices.size() && !r.von_mises.empty()) {
      std::vector<float> vm(r.von_mises.begin(), r.von_mises.end());
      for (float& v : vm) v = std::isfinite(v) ? v : 0.0f;
      data["von_mises"] = base64_of(vm);
    }
    if (r.supported.cols() > 0) data["supported"] = base64_of(flat(r.supported));
    for (const auto& L : r.loads) {
      const Eigen::Vector3d c = L.points.cols() > 0 ? Eigen::Vector3d(L.points.rowwise().mean())
                                                    : Eigen::Vector3d::Zero();
      data["loads"].push_back({{"name", L.name},
                               {"points", base64_of(flat(L.points))},
                               {"force", {L.force[0], L.force[1], L.force[2]}},
                               {"centroid", {c[0], c[1], c[2]}}});
    }
#ifdef HMPS_THREE_JS
    h << "<script>\n" << hmps_three_js << "\n</script>\n";
#endif
    h << "<script>window.HMPS_DATA = " << data.dump() << ";</script>\n<script>" << kViewer
      << "</script>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace hmps::formfinding
