#include "checkpoint.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::formfinding {

namespace {

constexpr char kMagic[8] = {'H', 'M', 'P', 'S', 'F', 'F', '0', '6'};

struct Writer {
  std::string buf;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_bytes(const void* p, size_t n) {
    if (n > 0) buf.append(static_cast<const char*>(p), n);
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf += s;
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    put_bytes(v.data(), v.size() * sizeof(T));
  }
  void put_matrix(const Eigen::MatrixXd& m) {
    put<std::uint64_t>(m.rows());
    put<std::uint64_t>(m.cols());
    put_bytes(m.data(), sizeof(double) * m.size());
  }
};

struct Reader {
  const std::string& buf;
  size_t pos = 0;
  // (no overflow: the counts come from the file)
  void need(std::uint64_t n) {
    if (n > buf.size() - pos) throw io::InputError("checkpoint", "truncated checkpoint file");
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::uint64_t count(size_t elem) {
    const auto n = get<std::uint64_t>();
    if (elem > 0 && n > (buf.size() - pos) / elem)
      throw io::InputError("checkpoint", "truncated checkpoint file");
    return n;
  }
  std::string get_string() {
    const auto n = count(1);
    std::string s = buf.substr(pos, n);
    pos += n;
    return s;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = count(sizeof(T));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), buf.data() + pos, n * sizeof(T));  // (no null pointers)
    pos += n * sizeof(T);
    return v;
  }
  Eigen::MatrixXd get_matrix() {
    const auto r = get<std::uint64_t>();
    if (r > (buf.size() - pos) / sizeof(double))
      throw io::InputError("checkpoint", "truncated checkpoint file");
    const auto c = count(r * sizeof(double));
    if (c > (std::uint64_t(1) << 31))
      throw io::InputError("checkpoint", "a matrix of impossible size in the checkpoint");
    Eigen::MatrixXd m(r, c);
    if (r * c > 0) std::memcpy(m.data(), buf.data() + pos, sizeof(double) * r * c);
    pos += sizeof(double) * r * c;
    return m;
  }
};

}  // namespace

void save_checkpoint(const std::filesystem::path& file, const LoopState& c) {
  Writer w;
  w.put_bytes(kMagic, sizeof(kMagic));
  w.put_string(c.domain_file);
  w.put_string(c.domain_digest);
  w.put<std::int32_t>(c.sites);
  w.put(c.l0);
  w.put<std::int32_t>(c.next_iteration);
  w.put<std::uint8_t>(c.done);
  w.put<std::int32_t>(c.status);
  w.put_string(c.message);
  w.put<std::uint8_t>(c.linear);
  w.put<std::int64_t>(c.target);
  w.put(c.solid_objective);
  w.put_vector(c.solid);
  w.put_vector(c.pinned);
  w.put_vector(c.warm_valid);
  w.put_matrix(c.alpha_prev);
  w.put_matrix(c.buckling_indicator);
  w.put<std::uint64_t>(c.warm.size());
  for (const auto& m : c.warm) w.put_matrix(m);
  w.put<std::uint64_t>(c.history.size());
  for (const IterationRecord& r : c.history) {
    w.put<std::int32_t>(r.iteration);
    w.put_vector(r.compliance);
    w.put(r.objective);
    w.put(r.volume_fraction);
    for (long v : {r.particles, r.removed, r.added, r.cleaned, r.newton, r.cg, r.rechecks})
      w.put<std::int64_t>(v);
    w.put<std::uint8_t>(r.linear);
    for (double v : {r.nonlinearity, r.build_s, r.solve_s, r.update_s, r.io_s, r.buckling_factor,
                     r.buckling_s})
      w.put(v);
    w.put_string(r.nonlinear_message);
  }
  w.put_vector(c.frames);
  w.put<std::uint8_t>(c.mirrored);
  w.put<std::int64_t>(c.solved_particles);
  io::write_file_atomic(file, w.buf);
}

LoopState load_checkpoint(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw io::InputError(
        "checkpoint", "no checkpoint " + file.string() +
                          (std::filesystem::exists(file, ec) ? " (not a regular file)"
                                                             : " (is this the folder of a run?)"));
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::InputError("checkpoint", "cannot read " + file.string());
  const std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < sizeof(kMagic) || std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0)
    throw io::InputError("checkpoint", file.string() + " is not an hmps form-finding checkpoint");
  Reader r{buf, sizeof(kMagic)};
  LoopState c;
  c.domain_file = r.get_string();
  c.domain_digest = r.get_string();
  c.sites = r.get<std::int32_t>();
  c.l0 = r.get<double>();
  c.next_iteration = r.get<std::int32_t>();
  c.done = r.get<std::uint8_t>();
  c.status = r.get<std::int32_t>();
  c.message = r.get_string();
  c.linear = r.get<std::uint8_t>();
  c.target = r.get<std::int64_t>();
  c.solid_objective = r.get<double>();
  c.solid = r.get_vector<std::uint8_t>();
  c.pinned = r.get_vector<std::uint8_t>();
  c.warm_valid = r.get_vector<std::uint8_t>();
  // the shapes of the fields, before they are assigned
  auto shaped = [&](Eigen::MatrixXd m, long rows, long cols) {
    if (m.size() == 0) return Eigen::MatrixXd(std::max(rows, 0l), std::max(cols, 0l));
    if ((rows >= 0 && m.rows() != rows) || (cols >= 0 && m.cols() != cols))
      throw io::InputError("checkpoint", "a field of the wrong shape in " + file.string());
    return m;
  };
  c.alpha_prev = shaped(r.get_matrix(), -1, 1);
  c.buckling_indicator = shaped(r.get_matrix(), -1, 1);
  const auto cases = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < cases; ++k) c.warm.push_back(shaped(r.get_matrix(), 3, -1));
  const auto rows = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < rows; ++k) {
    IterationRecord h;
    h.iteration = r.get<std::int32_t>();
    h.compliance = r.get_vector<double>();
    h.objective = r.get<double>();
    h.volume_fraction = r.get<double>();
    for (long* v : {&h.particles, &h.removed, &h.added, &h.cleaned, &h.newton, &h.cg, &h.rechecks})
      *v = r.get<std::int64_t>();
    h.linear = r.get<std::uint8_t>();
    for (double* v : {&h.nonlinearity, &h.build_s, &h.solve_s, &h.update_s, &h.io_s,
                      &h.buckling_factor, &h.buckling_s})
      *v = r.get<double>();
    h.nonlinear_message = r.get_string();
    c.history.push_back(h);
  }
  c.frames = r.get_vector<int>();
  c.mirrored = r.get<std::uint8_t>();
  c.solved_particles = r.get<std::int64_t>();
  if (r.pos != buf.size()) throw io::InputError("checkpoint", "trailing bytes in " + file.string());
  if (static_cast<int>(c.solid.size()) != c.sites ||
      static_cast<int>(c.warm_valid.size()) != c.sites ||
      static_cast<int>(c.pinned.size()) != c.sites)
    throw io::InputError("checkpoint", "inconsistent site counts in " + file.string());
  return c;
}

}  // namespace hmps::formfinding
