#include "model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "neighbors.hpp"
#include "state.hpp"

namespace hmps::solver {

double p_wave_speed(const Material& m) { return std::sqrt(m.p_wave_modulus() / m.density); }

long Model::free_dofs() const {
  long count = 0;
  for (std::uint8_t f : fixed)
    for (int a = 0; a < 3; ++a) count += (f >> a & 1) ? 0 : 1;
  return count;
}

double Model::load_norm() const { return load.norm(); }

void zero_fixed(const Model& m, Eigen::Matrix3Xd& x) {
  for (int i = 0; i < m.n; ++i)
    if (m.fixed[i])
      for (int c = 0; c < 3; ++c)
        if (m.fixed[i] >> c & 1) x(c, i) = 0;
}

namespace {

// a vector reflected across the axes `fl` (bit a: axis a): dst = R src
void reflect_vector(std::uint8_t fl, const double* src, double* dst) {
  for (int c = 0; c < 3; ++c) dst[c] = (fl >> c & 1) ? -src[c] : src[c];
}

// a column-major 3×3 tensor with column pitch `col` (3, or 4 with a zeroed pad) reflected
// across the axes `fl`: dst = R src R
void reflect_tensor(std::uint8_t fl, const double* src, double* dst, int col) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r)
      dst[col * c + r] = (((fl >> r) ^ (fl >> c)) & 1 ? -1.0 : 1.0) * src[col * c + r];
    if (col == 4) dst[col * c + 3] = 0;
  }
}

}  // namespace

void expand_mirror(const Model& m, Eigen::Matrix3Xd& x) {
  const int r = m.real();
  for (int g = 0; g < m.mirror.ghosts; ++g)
    reflect_vector(m.mirror.flip[g], x.col(m.mirror.source[g]).data(), x.col(r + g).data());
}

void expand_mirror_tensors(const Model& m, double* T, int stride) {
  const int real = m.real(), col = stride == 9 ? 3 : 4;  // column pitch
  for (int g = 0; g < m.mirror.ghosts; ++g)
    reflect_tensor(m.mirror.flip[g], T + stride * m.mirror.source[g], T + stride * (real + g), col);
}

MirrorImages mirror_images(const Eigen::Matrix3Xd& X, const std::vector<MirrorPlane>& planes,
                           double radius) {
  MirrorImages mi;
  std::vector<Eigen::Vector3d> pos;
  const int np = static_cast<int>(planes.size());
  const double on = 1e-9 * radius;
  for (int g = 1; g < (1 << np); ++g)
    for (int i = 0; i < X.cols(); ++i) {
      Eigen::Vector3d y = X.col(i);
      std::uint8_t fl = 0;
      bool near = true;
      for (int p = 0; p < np && near; ++p) {
        if (!(g >> p & 1)) continue;
        const double d = X(planes[p].axis, i) - planes[p].at;
        // a particle on the plane is its own image there; one farther than the radius has no
        // neighbour across it
        near = std::abs(d) > on && std::abs(d) < radius;
        y[planes[p].axis] = planes[p].at - d;
        fl |= static_cast<std::uint8_t>(1 << planes[p].axis);
      }
      if (!near) continue;
      pos.push_back(y);
      mi.source.push_back(i);
      mi.flip.push_back(fl);
    }
  mi.x.resize(3, static_cast<Eigen::Index>(pos.size()));
  for (size_t k = 0; k < pos.size(); ++k) mi.x.col(static_cast<Eigen::Index>(k)) = pos[k];
  return mi;
}

namespace {

// the radius is shrunk by this relative amount so that pairs at exactly re (w = 0) are
// excluded consistently by the search and by the stencil
constexpr double kRadiusShrink = 1e-9;

struct Stencil {
  int half = 0;           // offsets lie in [-half, half]³
  std::vector<int> slot;  // (2 half + 1)³ table: stencil index or -1
  std::vector<Eigen::Vector3i> offsets;
  int lookup(const Eigen::Vector3i& o) const {
    if ((o.array().abs() > half).any()) return -1;
    const int s = 2 * half + 1;
    return slot[((o[0] + half) * s + (o[1] + half)) * s + (o[2] + half)];
  }
};

Stencil make_stencil(double re_factor) {
  Stencil st;
  st.half = static_cast<int>(std::floor(re_factor));
  const int s = 2 * st.half + 1;
  st.slot.assign(s * s * s, -1);
  const double r2 = std::pow(re_factor * (1 - kRadiusShrink), 2);
  for (int a = -st.half; a <= st.half; ++a)
    for (int b = -st.half; b <= st.half; ++b)
      for (int c = -st.half; c <= st.half; ++c) {
        const int d2 = a * a + b * b + c * c;
        if (d2 == 0 || d2 >= r2) continue;
        st.slot[((a + st.half) * s + (b + st.half)) * s + (c + st.half)] =
            static_cast<int>(st.offsets.size());
        st.offsets.emplace_back(a, b, c);
      }
  return st;
}

}  // namespace

namespace {

// Model::quads: runs of four complete rows whose neighbours are the first row's shifted by one
// particle each (lattice order along the fastest axis), inside one reduction block
void mark_quads(Model& m) {
  m.quads.clear();
  if (m.stencil_size != 32) return;
  auto full = [&](int i) {
    return m.kind[i] == StencilKind::full && m.moment_col[i] < 0 &&
           m.offset[i + 1] - m.offset[i] == 32;
  };
  std::vector<std::uint8_t> quad(m.n, 0);
  bool any = false;
  for (int b = 0; b < m.n; b += kBlockSize) {
    const int end = std::min(m.n, b + kBlockSize);
    for (int i = b; i + 3 < end;) {
      bool ok = full(i) && full(i + 1) && full(i + 2) && full(i + 3);
      for (int s = 1; ok && s < 4; ++s)
        for (int k = 0; k < 32 && ok; ++k)
          ok = m.neighbor[m.offset[i + s] + k] == m.neighbor[m.offset[i] + k] + s;
      if (ok) {
        quad[i] = 1, any = true, i += 4;
      } else {
        ++i;
      }
    }
  }
  if (any) m.quads = std::move(quad);
}

}  // namespace

Model build_model(const Eigen::Matrix3Xd& X, double l0, double re_factor, const Material& material,
                  std::vector<std::uint8_t> fixed, Eigen::Matrix3Xd load,
                  const BuildOptions& options) {
  const BondFilter& keep = options.keep;
  Model m;
  m.n = static_cast<int>(X.cols());
  m.l0 = l0;
  m.re = re_factor * l0;
  m.volume = l0 * l0 * l0;
  m.material = material;
  m.lambda = material.lame_lambda();
  m.mu = material.shear_modulus();
  m.X = X;
  m.fixed = std::move(fixed);
  m.load = std::move(load);
  const int real = options.mirror ? m.n - options.mirror->ghosts : m.n;
  if (options.mirror) {
    // ghosts: all fixed, no load; real particles on a plane: weight ½ per plane, normal fixed
    m.mirror = *options.mirror;
    m.mirror.weight.assign(m.n, 0.0);
    for (int i = 0; i < real; ++i) {
      double w = 1;
      for (const MirrorPlane& p : m.mirror.planes)
        if (std::abs(X(p.axis, i) - p.at) < 1e-6 * l0) {
          w *= 0.5;
          m.fixed[i] |= static_cast<std::uint8_t>(1 << p.axis);
        }
      m.mirror.weight[i] = w;
      m.load.col(i) *= w;
    }
    for (int i = real; i < m.n; ++i) m.fixed[i] = kFixX | kFixY | kFixZ, m.load.col(i).setZero();
  }

  // complete lattice stencil: the shared head of the pair table
  const Stencil st = make_stencil(re_factor);
  const int K = static_cast<int>(st.offsets.size());
  m.stencil_size = K;
  std::vector<Eigen::Vector4d> table;
  double full_moment = 0;
  {
    double sw = 0, swr2 = 0;
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d r = st.offsets[k].cast<double>() * l0;
      const double w = m.re / r.norm() - 1;
      table.emplace_back(w * r[0], w * r[1], w * r[2], w);
      sw += w;
      swr2 += w * r.squaredNorm();
    }
    m.n0 = sw;
    m.lap_lambda = swr2 / sw;
    full_moment = swr2 / 3;  // A of the complete stencil is (Σ w r² / 3) I
  }

  // neighbour lists
  NeighborLists nl =
      options.neighbors ? *options.neighbors : find_neighbors(X, m.re * (1 - kRadiusShrink));
  if (keep) {
    // drop the pairs the filter rejects (rows stay sorted)
    std::vector<int> off(1, 0), idx;
    idx.reserve(nl.index.size());
    for (int i = 0; i < m.n; ++i) {
      for (int e = nl.offset[i]; e < nl.offset[i + 1]; ++e)
        if (keep(i, nl.index[e])) idx.push_back(nl.index[e]);
      off.push_back(static_cast<int>(idx.size()));
    }
    nl.offset = std::move(off);
    nl.index = std::move(idx);
  }
  if (real < m.n) {  // ghosts have no rows of their own
    nl.index.resize(nl.offset[real]);
    std::fill(nl.offset.begin() + real, nl.offset.end(), nl.offset[real]);
  }
  m.offset = std::move(nl.offset);
  m.neighbor = std::move(nl.index);
  const int E = m.entries();

  // lattice coordinates of particles that sit on the global lattice
  std::vector<Eigen::Vector3i> key(m.n);
  std::vector<char> aligned(m.n);
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Vector3d q = X.col(i) / l0 - Eigen::Vector3d::Constant(0.5);
    const Eigen::Vector3d r = q.array().round();
    key[i] = r.cast<int>();
    aligned[i] = (q - r).cwiseAbs().maxCoeff() < 1e-6;
  }

  // pair ids (per entry while building, compacted to the partial rows' below); complete rows
  // are reordered into stencil order
  std::vector<int> pid(E, -1);
  m.kind.assign(m.n, StencilKind::partial);
  const bool reusing = options.previous && options.reuse_from && options.renumber;
  std::vector<int> from(reusing ? m.n : 0, -1);  // the earlier model's particle of a reused row
  int reused = 0;
  auto reuse = [&](int i) { return reusing ? from[i] : -1; };
  // the earlier model's row, renumbered, where it lies on the lattice (off-lattice pairs have
  // ids of the earlier model's table)
  auto take_row = [&](int i, int b, int cnt) {
    const Model& pm = *options.previous;
    const int p = (*options.reuse_from)[i], pb = pm.offset[p];
    if (pm.offset[p + 1] - pb != cnt)
      throw ModelError{"build_model: a reused row does not match its neighbour list"};
    const int* ids = pm.pair_ids(p);
    for (int k = 0; k < cnt; ++k)
      if (ids[k] >= K || (*options.renumber)[pm.neighbor[pb + k]] < 0) return false;
    for (int k = 0; k < cnt; ++k) {
      m.neighbor[b + k] = (*options.renumber)[pm.neighbor[pb + k]];
      pid[b + k] = ids[k];
    }
    m.kind[i] = pm.kind[p];
    from[i] = p;
    ++reused;
    return true;
  };
  for (int i = 0; i < m.n; ++i) {
    const int b = m.offset[i], cnt = m.offset[i + 1] - b;
    if (reusing && (*options.reuse_from)[i] >= 0 && take_row(i, b, cnt)) continue;
    for (int e = b; e < b + cnt; ++e) {
      const int j = m.neighbor[e];
      const int s = aligned[i] && aligned[j] ? st.lookup(key[j] - key[i]) : -1;
      if (s >= 0) {
        pid[e] = s;
      } else {
        const Eigen::Vector3d r = X.col(j) - X.col(i);
        const double w = m.re / r.norm() - 1;
        pid[e] = static_cast<int>(table.size());
        table.emplace_back(w * r[0], w * r[1], w * r[2], w);
      }
    }
    bool complete = cnt == K;
    for (int e = b; e < b + cnt && complete; ++e) complete = pid[e] < K;
    if (!complete) continue;
    std::vector<int> row(K, -1);
    for (int e = b; e < b + cnt; ++e) row[pid[e]] = m.neighbor[e];
    if (std::find(row.begin(), row.end(), -1) != row.end()) continue;
    std::copy(row.begin(), row.end(), m.neighbor.begin() + b);
    for (int k = 0; k < K; ++k) pid[b + k] = k;
    m.kind[i] = StencilKind::full;
  }
  // only the partial rows keep their ids
  m.stencil_ids.resize(K);
  for (int k = 0; k < K; ++k) m.stencil_ids[k] = k;
  m.pair_offset.assign(m.n + 1, 0);
  for (int i = 0; i < m.n; ++i)
    m.pair_offset[i + 1] =
        m.pair_offset[i] + (m.kind[i] == StencilKind::full ? 0 : m.offset[i + 1] - m.offset[i]);
  m.pair.clear();
  m.pair.shrink_to_fit();
  m.pair.resize(m.pair_offset[m.n]);
  for (int i = 0; i < m.n; ++i)
    if (m.kind[i] != StencilKind::full)
      std::copy(pid.begin() + m.offset[i], pid.begin() + m.offset[i + 1],
                m.pair.begin() + m.pair_offset[i]);
  std::vector<int>().swap(pid);
  m.pair_table.resize(4, static_cast<Eigen::Index>(table.size()));
  for (size_t t = 0; t < table.size(); ++t)
    m.pair_table.col(static_cast<Eigen::Index>(t)) = table[t];

  // moment matrices A_i = Σ w r0 r0ᵀ and Σ w r0: the complete stencil's shared, the other
  // rows' (and every ghost's) in columns of their own
  int lifted = 0;
  // the complete stencil's A, summed in the order of a full row: every full row has exactly it
  Eigen::Matrix3d A_full = Eigen::Matrix3d::Zero();
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector4d t = m.pair_table.col(k);
    A_full += t.head<3>() * t.head<3>().transpose() / t[3];
  }
  Eigen::Map<Eigen::Matrix3d>(m.ainv_full.data()) = A_full.inverse();
  // columns: a row that may lose its full stencil (a lifted moment matrix) gets one first
  std::vector<int> column(m.n, -1);
  int own = 0;
  for (int i = 0; i < m.n; ++i)
    if (i >= real || m.kind[i] != StencilKind::full) column[i] = own++;
  m.Ainv.resize(9, own);
  m.wr_sum.setZero(3, own);
  for (int i = 0; i < real; ++i) {
    if (m.kind[i] == StencilKind::full) continue;  // the shared A⁻¹; Σ w r0 is zero by symmetry
    const int c = column[i];
    if (const int p = reuse(i); p >= 0) {
      m.Ainv.col(c) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(options.previous->ainv(p));
      m.wr_sum.col(c) = Eigen::Map<const Eigen::Vector3d>(options.previous->wr(p));
      continue;
    }
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
      const Eigen::Vector4d t = m.pair_table.col(m.pair_of(i, e));
      const Eigen::Vector3d wr = t.head<3>();
      A += wr * wr.transpose() / t[3];
      m.wr_sum.col(c) += wr;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
    const Eigen::Vector3d ev = es.eigenvalues();
    if (options.regularise_moments) {
      const double floor = 1e-2 * std::max(ev[2], full_moment);
      if (ev[0] < floor) {
        ++lifted;
        A = es.eigenvectors() * ev.cwiseMax(floor).asDiagonal() * es.eigenvectors().transpose();
      }
    }
    const bool singular = !(ev[0] > 1e-8 * std::max(ev[2], 1e-300));
    if (singular && options.lift_singular) {
      ++lifted;
      const double floor = 1e-2 * std::max(ev[2], full_moment);
      A = es.eigenvectors() * ev.cwiseMax(floor).asDiagonal() * es.eigenvectors().transpose();
    } else if (!options.regularise_moments && singular) {
      std::ostringstream os;
      os << "particle " << i << " at (" << X(0, i) << ", " << X(1, i) << ", " << X(2, i) << ") has "
         << (m.offset[i + 1] - m.offset[i])
         << " neighbours and a singular moment matrix A_i (neighbours all on a line or a plane);"
            " the body is too thin for this radius of influence";
      throw ModelError{os.str()};
    }
    Eigen::Map<Eigen::Matrix3d>(m.Ainv.col(c).data()) = A.inverse();
  }
  m.moment_col = std::move(column);
  // ghosts: their source's A⁻¹ and Σ w r0, reflected
  for (int g = 0; g < m.mirror.ghosts; ++g) {
    const int src = m.mirror.source[g], c = m.moment_col[real + g];
    reflect_tensor(m.mirror.flip[g], m.ainv(src), m.Ainv.col(c).data(), 3);
    reflect_vector(m.mirror.flip[g], m.wr(src), m.wr_sum.col(c).data());
  }
  mark_quads(m);
  if (options.lifted) *options.lifted = lifted;
  if (options.reused) *options.reused = reused;
  return m;
}

std::string free_rigid_motion(const Eigen::Matrix3Xd& X, const std::vector<std::uint8_t>& fixed) {
  // the rank of the six rigid-body motions restricted to the fixed components
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  long nf = 0;
  for (int i = 0; i < X.cols(); ++i)
    if (fixed[i]) centre += X.col(i), ++nf;
  if (nf == 0) return "all";
  centre /= double(nf);
  const double scale = (X.rowwise().maxCoeff() - X.rowwise().minCoeff()).maxCoeff() + 1e-300;
  Eigen::Matrix<double, 6, 6> N = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < X.cols(); ++i)
    for (int c = 0; c < 3; ++c) {
      if (!(fixed[i] >> c & 1)) continue;
      Eigen::Matrix<double, 6, 1> row = Eigen::Matrix<double, 6, 1>::Zero();
      row[c] = 1;
      const Eigen::Vector3d r = (X.col(i) - centre) / scale;
      for (int a = 0; a < 3; ++a) row[3 + a] = Eigen::Vector3d::Unit(a).cross(r)[c];
      N += row * row.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(N);
  if (es.eigenvalues()[0] >= 1e-10 * es.eigenvalues()[5]) return "";
  const char* names[6] = {"translation x",    "translation y",    "translation z",
                          "rotation about x", "rotation about y", "rotation about z"};
  int k;
  es.eigenvectors().col(0).cwiseAbs().maxCoeff(&k);
  return names[k];
}

}  // namespace hmps::solver

namespace hmps::solver {

std::string excessive_particle_force(const Eigen::Matrix3Xd& f, double E, double l0) {
  if (f.cols() == 0) return "";
  const double q = f.colwise().norm().maxCoeff() / (E * l0 * l0);
  if (q < 1) return "";
  char msg[240];
  std::snprintf(msg, sizeof msg,
                "the force on a particle reaches %.3g E l0^2, a strain of the order of %.0f %%: "
                "no elastic structure carries it (check the force's unit, N)",
                q, 100 * q);
  return msg;
}

}  // namespace hmps::solver
