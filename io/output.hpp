#pragma once
/// \file Output files: atomic writes, ParaView VTU/PVD, CSV and SVG line plots.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace hmps::io {

/// Creates `dir` (and parents) and checks that a file can be written there; returns an error
/// message or "" when it is writable.
std::string prepare_output_dir(const std::string& dir);

/// A file written through a temporary file in the same folder and a rename on commit(), so the
/// file is either absent, the old one, or complete; written in 1 MiB buffered chunks, so that a
/// large file need not be held in memory. An uncommitted file's temporary is removed by the
/// destructor. Every failure throws std::runtime_error naming the file and the system's error.
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& file);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Appends `bytes` bytes.
  void write(const void* data, std::size_t bytes);
  /// Writes what is buffered, closes, and renames the temporary onto the file.
  void commit();

 private:
  void flush();
  [[noreturn]] void fail(const std::string& what, int err);
  static constexpr std::size_t kBuffer = std::size_t(1) << 20;  ///< [bytes]
  std::filesystem::path file_, tmp_;
  int fd_ = -1;
  std::string buf_;
};

/// Writes `content` to `file` as an AtomicFile. Throws std::runtime_error on failure.
void write_file_atomic(const std::filesystem::path& file, const std::string& content);

/// Fault injection for the kill-and-resume tests: with HMPS_FAULT=POINT:N in the environment,
/// the N-th pass through `point` (counted from 1) kills the process with SIGKILL. Points:
/// "before_rename" and "after_rename" in write_file_atomic. Without the variable: nothing.
void fault_point(const char* point);

/// A per-point field of a VTU file: `components` doubles per point, point-major.
struct VtuField {
  std::string name;
  int components = 1;
  const double* data = nullptr;
  bool length = false;  ///< a length [m] (a displacement): written in the file's length unit
};

/// The length unit of an output file (the design domain's "units").
struct LengthUnit {
  std::string name = "m";  ///< "m" or "mm"
  double per_metre = 1;    ///< file units per metre (1000 for mm)
};

/// The unit named "m" or "mm"; throws std::invalid_argument otherwise.
LengthUnit length_unit(const std::string& name);

/// `s` with & < > " as XML entities (for text and attribute values of SVG, VTU and HTML).
std::string xml_escape(const std::string& s);

/// Serialises points [m] and point fields as a VTK UnstructuredGrid (vertex cells) with raw
/// binary appended data (little-endian, UInt64 headers). Points and length fields are written
/// in `unit`, which the file states as field data `metres_per_unit` (Float64, ascii).
std::string vtu_points(const Eigen::Matrix3Xd& points, const std::vector<VtuField>& fields,
                       const LengthUnit& unit = {});

/// The same VTU written to `file` as an AtomicFile, streamed: besides the caller's arrays it
/// holds buffers of fixed size (a few MiB), where vtu_points holds the whole file (8 bytes per
/// value, 17 more per point). Throws std::runtime_error on failure.
void write_vtu_points(const std::filesystem::path& file, const Eigen::Matrix3Xd& points,
                      const std::vector<VtuField>& fields, const LengthUnit& unit = {});

/// Serialises a ParaView collection of (time [s], relative file name) frames.
std::string pvd_collection(const std::vector<std::pair<double, std::string>>& frames);

/// One curve of a line plot.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

/// Options of a line plot.
struct PlotOptions {
  std::string title, xlabel, ylabel;
  bool log_x = false, log_y = false;
  int width = 720, height = 440;  ///< [px]
};

/// A self-contained SVG line plot of the series with axes, ticks and a legend.
std::string svg_line_plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace hmps::io

namespace hmps::io {

/// Largest VTU file read [bytes].
constexpr std::uintmax_t kMaxVtuBytes = std::uintmax_t(4) << 30;

/// Points and one optional point array of a VTU written by vtu_points (raw appended data).
struct VtuPoints {
  Eigen::Matrix3Xd points;  ///< 3×n [file units]
  Eigen::MatrixXd array;    ///< components×n of the requested array (empty when absent)
  /// With several names requested: components×n per name, in their order (empty when absent).
  std::vector<Eigen::MatrixXd> arrays;
  /// The file's field data metres_per_unit (0.001: millimetres); 0 when the file has none
  /// (files of hmps before units: metres).
  double metres_per_unit = 0;
};

/// Reads the points (and the array named `array_name`, if present) of a VTU file written by
/// vtu_points. Throws std::runtime_error naming the file for other layouts, for arrays that do
/// not lie inside the data with their stated sizes, and for values that are not finite.
VtuPoints read_vtu_points(const std::filesystem::path& file, const std::string& array_name = "");

/// The same with several arrays, read in one pass (VtuPoints::arrays; `array` is the first).
VtuPoints read_vtu_points(const std::filesystem::path& file,
                          const std::vector<std::string>& array_names);

}  // namespace hmps::io
