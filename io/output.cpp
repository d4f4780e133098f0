#include "output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hmps::io {

std::string prepare_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) return "cannot create output folder " + dir;
  const fs::path probe = fs::path(dir) / (".hmps-write-test" + std::to_string(getpid()));
  {
    std::ofstream out(probe);
    if (!out || !(out << "x") || !out.flush()) {
      fs::remove(probe, ec);
      return "output folder " + dir + " is not writable";
    }
  }
  fs::remove(probe, ec);
  return "";
}

void write_file_atomic(const std::filesystem::path& file, const std::string& content) {
  const std::filesystem::path tmp =
      file.parent_path() / ("." + file.filename().string() + ".tmp" + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot rename to " + file.string());
  }
}

namespace {
void append_block(std::string& blob, const void* data, std::uint64_t bytes) {
  blob.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
  blob.append(reinterpret_cast<const char*>(data), bytes);
}
}  // namespace

std::string vtu_points(const Eigen::Matrix3Xd& points, const std::vector<VtuField>& fields) {
  const std::uint64_t n = static_cast<std::uint64_t>(points.cols());
  std::ostringstream xml;
  std::string blob;
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n"
      << "<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n<PointData>\n";
  for (const VtuField& f : fields) {
    xml << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\""
        << f.components << "\" format=\"appended\" offset=\"" << blob.size() << "\"/>\n";
    append_block(blob, f.data, n * f.components * sizeof(double));
  }
  xml << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\""
      << blob.size() << "\"/>\n</Points>\n";
  append_block(blob, points.data(), n * 3 * sizeof(double));
  std::vector<std::int64_t> conn(n), offs(n);
  std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  for (std::uint64_t i = 0; i < n; ++i) conn[i] = static_cast<std::int64_t>(i), offs[i] = i + 1;
  xml << "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\""
      << blob.size() << "\"/>\n";
  append_block(blob, conn.data(), n * 8);
  xml << "<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"" << blob.size()
      << "\"/>\n";
  append_block(blob, offs.data(), n * 8);
  xml << "<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"" << blob.size()
      << "\"/>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  append_block(blob, types.data(), n);
  std::string out = xml.str();
  out += blob;
  out += "\n</AppendedData>\n</VTKFile>\n";
  return out;
}

std::string pvd_collection(const std::vector<std::pair<double, std::string>>& frames) {
  std::ostringstream os;
  os.precision(17);
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, f] : frames)
    os << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << f << "\"/>\n";
  os << "</Collection>\n</VTKFile>\n";
  return os.str();
}

namespace {

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else
      o += c;
  }
  return o;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// "nice" tick positions covering [lo, hi]
std::vector<double> ticks(double lo, double hi, bool log) {
  std::vector<double> t;
  if (log) {
    for (double e = std::floor(lo); e <= std::ceil(hi) + 1e-9; e += 1)
      if (e >= lo - 1e-9 && e <= hi + 1e-9) t.push_back(e);
    return t;
  }
  const double span = hi - lo;
  const double raw = span / 6, mag = std::pow(10, std::floor(std::log10(raw)));
  const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step)
    t.push_back(std::abs(v) < 1e-12 * span ? 0 : v);
  return t;
}

}  // namespace

std::string svg_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  static const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                 "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  auto tx = [&](double v) { return o.log_x ? std::log10(std::max(v, 1e-300)) : v; };
  auto ty = [&](double v) { return o.log_y ? std::log10(std::max(v, 1e-300)) : v; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      x0 = std::min(x0, tx(s.x[k])), x1 = std::max(x1, tx(s.x[k]));
      y0 = std::min(y0, ty(s.y[k])), y1 = std::max(y1, ty(s.y[k]));
    }
  if (!(x1 > x0)) x0 -= 1, x1 += 1;
  if (!(y1 > y0)) y0 -= 1, y1 += 1;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  const double L = 80, R = 20, T = 40, B = 55;
  const double W = o.width - L - R, Hh = o.height - T - B;
  auto px = [&](double v) { return L + (v - x0) / (x1 - x0) * W; };
  auto py = [&](double v) { return T + (y1 - v) / (y1 - y0) * Hh; };
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << o.width << "\" height=\""
     << o.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
     << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
     << "<text x=\"" << o.width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">"
     << esc(o.title) << "</text>\n";
  for (double t : ticks(x0, x1, o.log_x)) {
    os << "<line x1=\"" << px(t) << "\" y1=\"" << T << "\" x2=\"" << px(t) << "\" y2=\"" << T + Hh
       << "\" stroke=\"#eee\"/>\n<text x=\"" << px(t) << "\" y=\"" << T + Hh + 16
       << "\" text-anchor=\"middle\">" << fmt(o.log_x ? std::pow(10, t) : t) << "</text>\n";
  }
  for (double t : ticks(y0, y1, o.log_y)) {
    os << "<line x1=\"" << L << "\" y1=\"" << py(t) << "\" x2=\"" << L + W << "\" y2=\"" << py(t)
       << "\" stroke=\"#eee\"/>\n<text x=\"" << L - 6 << "\" y=\"" << py(t) + 4
       << "\" text-anchor=\"end\">" << fmt(o.log_y ? std::pow(10, t) : t) << "</text>\n";
  }
  os << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W << "\" height=\"" << Hh
     << "\" fill=\"none\" stroke=\"black\"/>\n"
     << "<text x=\"" << L + W / 2 << "\" y=\"" << o.height - 12 << "\" text-anchor=\"middle\">"
     << esc(o.xlabel) << "</text>\n"
     << "<text transform=\"translate(16," << T + Hh / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
     << esc(o.ylabel) << "</text>\n";
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const char* col = colors[k % 8];
    os << "<polyline fill=\"none\" stroke=\"" << col << "\" stroke-width=\"1.5\" points=\"";
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
        os << px(tx(s.x[i])) << "," << py(ty(s.y[i])) << " ";
    os << "\"/>\n";
    const double ly = T + 16 + 16 * k;
    os << "<line x1=\"" << L + W - 150 << "\" y1=\"" << ly - 4 << "\" x2=\"" << L + W - 130
       << "\" y2=\"" << ly - 4 << "\" stroke=\"" << col << "\" stroke-width=\"2\"/>\n"
       << "<text x=\"" << L + W - 125 << "\" y=\"" << ly << "\">" << esc(s.label) << "</text>\n";
  }
  os << "</svg>\n";
  return os.str();
}

}  // namespace hmps::io

namespace hmps::io {

namespace {
// the value of attribute `key` in `tag`
std::string attribute(const std::string& tag, const std::string& key) {
  const std::string k = key + "=\"";
  const size_t a = tag.find(k);
  if (a == std::string::npos) return "";
  const size_t b = tag.find('"', a + k.size());
  return tag.substr(a + k.size(), b - a - k.size());
}
}  // namespace

VtuPoints read_vtu_points(const std::filesystem::path& file, const std::string& array_name) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t blob_at = data.find("<AppendedData encoding=\"raw\">");
  const size_t piece = data.find("<Piece ");
  if (blob_at == std::string::npos || piece == std::string::npos)
    throw std::runtime_error(file.string() + " is not a raw-appended VTU written by hmps");
  const size_t start = data.find('_', blob_at) + 1;
  const long n = std::stol(attribute(data.substr(piece, 200), "NumberOfPoints"));
  auto read_block = [&](size_t offset, long comps) {
    std::uint64_t bytes = 0;
    if (start + offset + 8 > data.size()) throw std::runtime_error(file.string() + " is truncated");
    std::memcpy(&bytes, data.data() + start + offset, 8);
    if (bytes != std::uint64_t(n * comps * 8) || start + offset + 8 + bytes > data.size())
      throw std::runtime_error(file.string() + " has an unexpected array size");
    Eigen::MatrixXd m(comps, n);
    std::memcpy(m.data(), data.data() + start + offset + 8, bytes);
    return m;
  };
  VtuPoints out;
  const size_t pts = data.find("<Points>");
  const size_t pa = data.find("<DataArray", pts);
  const std::string ptag = data.substr(pa, data.find('>', pa) - pa);
  out.points = read_block(std::stoul(attribute(ptag, "offset")), 3);
  if (!array_name.empty()) {
    const size_t a = data.find("Name=\"" + array_name + "\"");
    if (a != std::string::npos && a < blob_at) {
      const size_t t0 = data.rfind("<DataArray", a);
      const std::string tag = data.substr(t0, data.find('>', t0) - t0);
      const long comps = std::stol(attribute(tag, "NumberOfComponents"));
      out.array = read_block(std::stoul(attribute(tag, "offset")), comps);
    }
  }
  return out;
}

}  // namespace hmps::io
