#include "output.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace hmps::io {

std::string prepare_output_dir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    return "cannot create output folder " + dir + (ec ? ": " + ec.message() : std::string());
  const fs::path probe = fs::path(dir) / (".hmps-write-test" + std::to_string(getpid()));
  {
    std::ofstream out(probe);
    if (!out || !(out << "x") || !out.flush()) {
      const int err = errno;
      fs::remove(probe, ec);
      return "output folder " + dir + " is not writable: " + std::strerror(err);
    }
  }
  fs::remove(probe, ec);
  return "";
}

void fault_point(const char* point) {
  static const std::string spec = [] {
    const char* v = std::getenv("HMPS_FAULT");
    return std::string(v ? v : "");
  }();
  if (spec.empty()) return;
  static long passes = 0;
  const size_t colon = spec.rfind(':');
  if (colon == std::string::npos || spec.compare(0, colon, point) != 0) return;
  if (++passes == std::atol(spec.c_str() + colon + 1)) ::kill(::getpid(), SIGKILL);
}

AtomicFile::AtomicFile(const std::filesystem::path& file)
    : file_(file),
      tmp_(file.parent_path() /
           ("." + file.filename().string() + ".tmp" + std::to_string(getpid()))) {
  // POSIX writes, so that the error is the system's (ENOSPC, EACCES, EROFS ...)
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error("cannot write " + file_.string() + ": " + std::strerror(err));
  }
  buf_.reserve(kBuffer);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const std::string& what, int err) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  tmp_.clear();
  throw std::runtime_error("cannot write " + file_.string() + ": " + what + ": " +
                           std::strerror(err));
}

void AtomicFile::flush() {
  const char* p = buf_.data();
  std::size_t left = buf_.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) fail("writing", w < 0 ? errno : EIO);
    p += w, left -= static_cast<std::size_t>(w);
  }
  buf_.clear();
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (fd_ < 0) throw std::logic_error("AtomicFile::write after commit");
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const std::size_t n = std::min(bytes, kBuffer - buf_.size());
    buf_.append(p, n);
    p += n, bytes -= n;
    if (buf_.size() == kBuffer) flush();
  }
}

void AtomicFile::commit() {
  flush();
  // no fsync: a killed process leaves the old file or the new one (the rename is atomic);
  // only a crash of the machine itself could lose the newest file
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("closing", errno);
  fault_point("before_rename");
  if (::rename(tmp_.c_str(), file_.c_str()) != 0) fail("renaming", errno);
  tmp_.clear();
  fault_point("after_rename");
}

void write_file_atomic(const std::filesystem::path& file, const std::string& content) {
  AtomicFile f(file);
  f.write(content.data(), content.size());
  f.commit();
}

LengthUnit length_unit(const std::string& name) {
  if (name == "m") return {"m", 1.0};
  if (name == "mm") return {"mm", 1e3};
  throw std::invalid_argument("unknown length unit \"" + name + "\" (m or mm)");
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

namespace {

using Sink = std::function<void(const void* data, std::size_t bytes)>;

// a VTU of vertex cells with raw appended data, written piece by piece to `sink`
void stream_vtu(const Sink& sink, const Eigen::Matrix3Xd& points,
                const std::vector<VtuField>& fields, const LengthUnit& unit) {
  const std::uint64_t n = static_cast<std::uint64_t>(points.cols());
  // the header lists every array's offset in the appended data: a block is its UInt64 byte
  // count, then the bytes
  std::uint64_t at = 0;
  auto next = [&](std::uint64_t bytes) {
    const std::uint64_t here = at;
    at += sizeof(std::uint64_t) + bytes;
    return here;
  };
  std::ostringstream xml;
  xml.precision(17);
  xml << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n"
      << "<!-- lengths (points, displacements) in " << unit.name << " -->\n"
      << "<FieldData>\n<DataArray type=\"Float64\" Name=\"metres_per_unit\" "
         "NumberOfTuples=\"1\" format=\"ascii\">"
      << 1.0 / unit.per_metre
      << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"hmps_vtu_version\" "
         "NumberOfTuples=\"1\" format=\"appended\" offset=\""
      << next(1) << "\"/>\n</FieldData>\n"
      << "<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n<PointData>\n";
  // a 1-byte first block puts every later block at an offset ≡ 1 (mod 8): meshio's raw-data
  // reader re-numbers offsets to base64 positions (multiples of 4) as it goes and then looks
  // arrays up by offset, so a later raw offset equal to an earlier base64 one (it happened:
  // 1,896 points, the points array at 121,392) made it read the wrong array
  for (const VtuField& f : fields)
    xml << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\""
        << f.components << "\" format=\"appended\" offset=\""
        << next(n * f.components * sizeof(double)) << "\"/>\n";
  xml << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\""
      << next(n * 3 * sizeof(double)) << "\"/>\n</Points>\n";
  xml << "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\""
      << next(n * 8) << "\"/>\n";
  xml << "<DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"" << next(n * 8)
      << "\"/>\n";
  xml << "<DataArray type=\"UInt8\" Name=\"types\" format=\"appended\" offset=\"" << next(n)
      << "\"/>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  const std::string head = xml.str();
  sink(head.data(), head.size());

  // the blocks, in the order of the header; scaled and generated arrays in chunks
  constexpr std::uint64_t kChunk = 8192;
  std::vector<double> scaled;
  std::vector<std::int64_t> ints;
  auto block_size = [&](std::uint64_t bytes) { sink(&bytes, sizeof bytes); };
  auto doubles = [&](const double* data, std::uint64_t count, double factor) {
    block_size(count * sizeof(double));
    if (factor == 1) return sink(data, count * sizeof(double));
    for (std::uint64_t s = 0; s < count; s += kChunk) {
      const std::uint64_t m = std::min(kChunk, count - s);
      scaled.assign(data + s, data + s + m);
      for (double& v : scaled) v *= factor;
      sink(scaled.data(), m * sizeof(double));
    }
  };
  auto counting = [&](std::int64_t first) {  // first, first + 1, ..., n values
    block_size(n * 8);
    for (std::uint64_t s = 0; s < n; s += kChunk) {
      const std::uint64_t m = std::min(kChunk, n - s);
      ints.resize(m);
      for (std::uint64_t k = 0; k < m; ++k) ints[k] = first + static_cast<std::int64_t>(s + k);
      sink(ints.data(), m * 8);
    }
  };
  const std::uint8_t version = 1;
  block_size(1);
  sink(&version, 1);
  for (const VtuField& f : fields)
    doubles(f.data, n * f.components, f.length ? unit.per_metre : 1.0);
  doubles(points.data(), n * 3, unit.per_metre);
  counting(0);  // connectivity: cell i is point i
  counting(1);  // offsets: each cell ends after its one point
  block_size(n);
  const std::vector<std::uint8_t> types(std::min(n, kChunk), 1);  // VTK_VERTEX
  for (std::uint64_t s = 0; s < n; s += kChunk) sink(types.data(), std::min(kChunk, n - s));
  const char tail[] = "\n</AppendedData>\n</VTKFile>\n";
  sink(tail, sizeof tail - 1);
}

}  // namespace

std::string vtu_points(const Eigen::Matrix3Xd& points, const std::vector<VtuField>& fields,
                       const LengthUnit& unit) {
  std::string out;
  stream_vtu([&](const void* d, std::size_t b) { out.append(static_cast<const char*>(d), b); },
             points, fields, unit);
  return out;
}

void write_vtu_points(const std::filesystem::path& file, const Eigen::Matrix3Xd& points,
                      const std::vector<VtuField>& fields, const LengthUnit& unit) {
  AtomicFile f(file);
  stream_vtu([&](const void* d, std::size_t b) { f.write(d, b); }, points, fields, unit);
  f.commit();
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
     << xml_escape(o.title) << "</text>\n";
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
     << xml_escape(o.xlabel) << "</text>\n"
     << "<text transform=\"translate(16," << T + Hh / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
     << xml_escape(o.ylabel) << "</text>\n";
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
       << "<text x=\"" << L + W - 125 << "\" y=\"" << ly << "\">" << xml_escape(s.label)
       << "</text>\n";
  }
  os << "</svg>\n";
  return os.str();
}

}  // namespace hmps::io

namespace hmps::io {

namespace {
// the value of attribute `key` in `tag` ("" when absent)
std::string attribute(const std::string& tag, const std::string& key) {
  const std::string k = " " + key + "=\"";
  const size_t a = tag.find(k);
  if (a == std::string::npos) return "";
  const size_t b = tag.find('"', a + k.size());
  if (b == std::string::npos) return "";
  return tag.substr(a + k.size(), b - a - k.size());
}

// a non-negative decimal integer of at most 18 digits, or -1
long long count_of(const std::string& text) {
  if (text.empty() || text.size() > 18) return -1;
  long long v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return -1;
    v = 10 * v + (c - '0');
  }
  return v;
}
}  // namespace

VtuPoints read_vtu_points(const std::filesystem::path& file, const std::string& array_name) {
  VtuPoints out = read_vtu_points(file, std::vector<std::string>{array_name});
  out.arrays.clear();
  return out;
}

VtuPoints read_vtu_points(const std::filesystem::path& file,
                          const std::vector<std::string>& array_names) {
  const std::string name = file.string();
  auto bad = [&](const std::string& why) { return std::runtime_error(name + ": " + why); };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw bad(std::filesystem::exists(file, ec) ? "not a regular file" : "no such file");
  if (std::filesystem::file_size(file, ec) > kMaxVtuBytes || ec)
    throw bad("larger than " + std::to_string(kMaxVtuBytes >> 30) + " GiB, the limit of a VTU");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw bad(std::string("cannot read: ") + std::strerror(errno));
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t blob_at = data.find("<AppendedData encoding=\"raw\">");
  if (blob_at == std::string::npos) throw bad("not a raw-appended VTU written by hmps");
  const std::string header = data.substr(0, blob_at);
  const size_t underscore = data.find('_', blob_at);
  if (underscore == std::string::npos) throw bad("is truncated (no appended data)");
  const size_t start = underscore + 1;
  const size_t blob = data.size() - start;  // bytes of appended data (and the closing tags)
  const size_t piece = header.find("<Piece ");
  if (piece == std::string::npos) throw bad("has no <Piece>");
  const long long n =
      count_of(attribute(header.substr(piece, header.find('>', piece) - piece), "NumberOfPoints"));
  if (n < 0 || std::uint64_t(n) > blob / 24) throw bad("has an impossible NumberOfPoints");
  // every appended array must lie inside the data, with the size its header says
  auto block = [&](const std::string& tag, long long comps, size_t bytes_per) -> size_t {
    const long long off = count_of(attribute(tag, "offset"));
    if (off < 0 || std::uint64_t(off) > blob || blob - std::uint64_t(off) < 8)
      throw bad("is truncated (an array's offset lies beyond the data)");
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, data.data() + start + off, 8);
    if (bytes != std::uint64_t(n) * std::uint64_t(comps) * bytes_per ||
        bytes > blob - std::uint64_t(off) - 8)
      throw bad("is truncated or has an unexpected array size");
    return start + static_cast<size_t>(off) + 8;
  };
  VtuPoints out;
  out.arrays.resize(array_names.size());
  bool have_points = false;
  const size_t pts_open = header.find("<Points>"), pts_close = header.find("</Points>");
  const size_t fd_open = header.find("<FieldData>"), fd_close = header.find("</FieldData>");
  for (size_t at = header.find("<DataArray"); at != std::string::npos;
       at = header.find("<DataArray", at + 1)) {
    const size_t end = header.find('>', at);
    if (end == std::string::npos) throw bad("has an unterminated <DataArray>");
    const std::string tag = header.substr(at, end - at);
    if (fd_open != std::string::npos && at > fd_open && at < fd_close) {
      // field data: the length unit, an ascii number
      if (attribute(tag, "Name") != "metres_per_unit") continue;
      const size_t close = header.find("</DataArray>", end);
      if (close == std::string::npos) throw bad("has an unterminated <DataArray>");
      const std::string text = header.substr(end + 1, close - end - 1);
      char* stop = nullptr;
      const double v = std::strtod(text.c_str(), &stop);
      if (stop == text.c_str() || !(v >= 1e-9 && v <= 1e9))
        throw bad("has a metres_per_unit that is not a number in [1e-9, 1e9]");
      out.metres_per_unit = v;
      continue;
    }
    const std::string type = attribute(tag, "type");
    const size_t per = type == "Float64" || type == "Int64" ? 8 : type == "UInt8" ? 1 : 0;
    if (per == 0) throw bad("has an array of type \"" + type + "\" (hmps writes Float64)");
    const long long comps = attribute(tag, "NumberOfComponents").empty()
                                ? 1
                                : count_of(attribute(tag, "NumberOfComponents"));
    if (comps < 1 || comps > 64) throw bad("has an impossible NumberOfComponents");
    const size_t first = block(tag, comps, per);
    const bool is_points = pts_open != std::string::npos && at > pts_open && at < pts_close;
    const std::string array = attribute(tag, "Name");
    if (is_points && (comps != 3 || type != "Float64"))
      throw bad("has points that are not 3 Float64 components");
    const auto wanted = std::find(array_names.begin(), array_names.end(), array);
    if (is_points || (!array.empty() && wanted != array_names.end() && type == "Float64")) {
      Eigen::MatrixXd m(comps, n);
      if (n > 0) std::memcpy(m.data(), data.data() + first, size_t(n) * size_t(comps) * 8);
      if (!m.allFinite()) throw bad("array \"" + array + "\" has a value that is not finite");
      if (is_points && !have_points)
        out.points = m, have_points = true;
      else if (is_points)
        throw bad("has more than one points array");
      else
        for (size_t k = 0; k < array_names.size(); ++k)  // a name may be asked for twice
          if (array_names[k] == array) out.arrays[k] = m;
    }
  }
  if (!have_points) throw bad("has no <Points> array");
  if (!out.arrays.empty()) out.array = out.arrays[0];
  return out;
}

}  // namespace hmps::io
