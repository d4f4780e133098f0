#include "multigrid.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cassert>
#include <climits>
#include <cmath>
#include <unordered_map>

#include "block_jacobi.hpp"
#include "lattice.hpp"

namespace hmps::solver {

namespace {

int floor_div2(int k) { return k >= 0 ? k / 2 : -((1 - k) / 2); }

// particle loops of the cycle run in parallel above this size
constexpr int kParallelMin = 2048;
// the cycle's vector loops (a D⁻¹ sweep, the prolongation: a few flops per particle) only
// above this size: a parallel region costs about 20 µs on this 2-core VM with passive waits, as
// much as such a loop over 30,000 particles (timers on the 64 × 32 × 32 cantilever's form
// finding, two runs each, the same history: the smoother's D⁻¹ sweeps 0.99 / 1.13 s in parallel
// above 2,048 particles against 0.55 / 0.57 s serial, the prolongation 0.75 / 0.88 against
// 0.60 / 0.65 s)
constexpr int kVectorParallelMin = 65536;

// site ids by integer lattice key: a dense array over the keys' bounding box where that box
// is small against the number of sites (a compact body), else a hash map (a sparse shell in a
// large box); ids are handed out by the caller, in the order of first insertion
class KeyIndex {
 public:
  /// keys within [lo, hi] per axis; `sites`: about how many will be inserted
  KeyIndex(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, long sites) : lo_(lo) {
    dims_ = (hi - lo).array() + 1;
    const long cells = long(dims_[0]) * dims_[1] * dims_[2];
    if (cells <= 8 * sites + 4096) dense_.assign(cells, -1);
  }
  /// the id of `k`, inserting `next` for it when absent; second: whether it was inserted
  std::pair<int, bool> emplace(const Eigen::Vector3i& k, int next) {
    if (dense_.empty()) {
      const auto it = map_.emplace(lattice_key(k), next);
      return {it.first->second, it.second};
    }
    int& c = dense_[flat(k)];
    if (c >= 0) return {c, false};
    c = next;
    return {next, true};
  }
  bool hashed() const { return dense_.empty(); }
  /// the id of `k`, −1 when absent (outside the box included)
  int find(const Eigen::Vector3i& k) const {
    if (dense_.empty()) {
      const auto it = map_.find(lattice_key(k));
      return it == map_.end() ? -1 : it->second;
    }
    const Eigen::Vector3i d = k - lo_;
    if ((d.array() < 0).any() || (d.array() >= dims_.array()).any()) return -1;
    return dense_[flat(k)];
  }

 private:
  long flat(const Eigen::Vector3i& k) const {
    const Eigen::Vector3i d = k - lo_;
    return (long(d[0]) * dims_[1] + d[1]) * dims_[2] + d[2];
  }
  Eigen::Vector3i lo_, dims_;
  std::vector<int> dense_;
  std::unordered_map<std::int64_t, int> map_;
};

}  // namespace

struct Multigrid::Level {
  const Model* m = nullptr;
  std::unique_ptr<Model> own;
  Eigen::Vector3d
      h;     // lattice spacing per axis [m]: X = (k + ½) h  // coarse levels own their model
  State st;  // coarse levels: the restricted deformation
  TangentScratch sc;
  std::vector<SymBlock> dinv;  // block-Jacobi inverse blocks (fixed rows identity)
  double lmax = 1;             // estimate of λmax(D⁻¹K), with a safety factor
  // prolongation to this level from the next coarser one: fine i ← Σ w coarse J (CSR); the
  // weights in single precision (products of ¾ and ¼, renormalised; the restriction scatters
  // the same values, so the cycle stays symmetric), up to 8 per fine particle
  std::vector<int> p_off, p_idx;
  std::vector<float> p_w;
  // its transpose, the restriction, as a scatter over the same rows (no second copy): the rows
  // in chunks of kChunk, chunk k of colour k mod colours; chunks of one colour write disjoint
  // coarse ranges, so they run in parallel and every coarse sum is taken in one order whatever
  // the thread count (colours 0: one serial pass)
  int colours = 0;
  Eigen::VectorXd p_wsum;  // per coarse site, the sum of its weights (averages of update())
  // right-hand side, iterate, residual, step, product scratch; the fine level has no b, x or t
  // of its own: during apply() they are the caller's r, z and work (Multigrid::b, scratch)
  Eigen::Matrix3Xd b, x, r, d, t;
  // a W-cycle's weight of the second coarse correction (see Multigrid::Multigrid)
  double omega = 1;
  std::uint8_t hashed = 0;  // coarse levels: sites indexed through a hash map (KeyIndex)
};

namespace {

constexpr int kChunk = 1024;  // fine rows per chunk of the restriction's scatter
// fine rows from which the scatter's colours run in parallel: below, one serial pass is faster
// than a parallel region per colour (the form finder's levels: thousands of rows, many cycles)
constexpr int kScatterParallelMin = 16384;

// the fewest colours (2 to 8) under which the chunks of P's rows of one colour write disjoint,
// ordered coarse ranges; 0 when none does (the scatter then runs serially)
int scatter_colours(const std::vector<int>& off, const std::vector<int>& idx) {
  const int rows = static_cast<int>(off.size()) - 1;
  const int chunks = (rows + kChunk - 1) / kChunk;
  std::vector<int> lo(chunks, INT_MAX), hi(chunks, -1);
  for (int k = 0; k < chunks; ++k)
    for (int e = off[k * kChunk]; e < off[std::min(rows, (k + 1) * kChunk)]; ++e)
      lo[k] = std::min(lo[k], idx[e]), hi[k] = std::max(hi[k], idx[e]);
  for (int colours = 2; colours <= 8; ++colours) {
    bool ok = true;
    for (int c = 0; c < colours && ok; ++c) {
      int top = -1;  // the highest coarse index written by this colour's earlier chunks
      for (int k = c; k < chunks && ok; k += colours) {
        if (hi[k] < 0) continue;  // no entries
        ok = lo[k] > top;
        top = hi[k];
      }
    }
    if (ok) return colours;
  }
  return 0;
}

}  // namespace

void Multigrid::restrict_to(const Level& F, const Eigen::Matrix3Xd& in,
                            Eigen::Matrix3Xd& out) const {
  out.setZero();
  const int rows = static_cast<int>(F.p_off.size()) - 1;
  const int chunks = (rows + kChunk - 1) / kChunk;
  auto chunk = [&](int k) {
    for (int i = k * kChunk; i < std::min(rows, (k + 1) * kChunk); ++i)
      for (int e = F.p_off[i]; e < F.p_off[i + 1]; ++e)
        out.col(F.p_idx[e]) += double(F.p_w[e]) * in.col(i);
  };
  if (F.colours == 0 || rows < kScatterParallelMin) {
    for (int k = 0; k < chunks; ++k) chunk(k);  // the same order as the coloured passes
    return;
  }
  for (int c = 0; c < F.colours; ++c) {
#pragma omp parallel for schedule(static)
    for (int k = c; k < chunks; k += F.colours) chunk(k);
  }
}

Multigrid::~Multigrid() = default;

Multigrid::Multigrid(const Model& fine, std::vector<SymBlock> fine_dinv, const MultigridOptions& o)
    : o_(o) {
  auto add_level = [&](const Model* m, std::unique_ptr<Model> own) {
    auto L = std::make_unique<Level>();
    L->m = m;
    L->own = std::move(own);
    // the fine level's right-hand side, iterate and scratch are the caller's during apply()
    for (auto* v : {&L->r, &L->d}) v->setZero(3, m->n);
    if (!levels_.empty())
      for (auto* v : {&L->b, &L->x, &L->t}) v->setZero(3, m->n);
    levels_.push_back(std::move(L));
  };
  add_level(&fine, nullptr);
  levels_[0]->h = Eigen::Vector3d::Constant(fine.l0);
  levels_[0]->dinv = std::move(fine_dinv);

  // coarsen while the level is larger than the dense limit: 2× along every axis, or, where
  // that leaves a body too thin for the radius of influence (a plate two particles thick),
  // semi-coarsening that keeps the thinnest axis (or two) at its spacing
  while (static_cast<int>(levels_.size()) < o.max_levels &&
         levels_.back()->m->n > o.coarsest_particles) {
    Level& F = *levels_.back();
    const Model& m = *F.m;
    // a mirrored fine model coarsens its real particles (the coarse level's own images are
    // added below where the planes lie on its lattice)
    const int nr = m.real();
    std::vector<Eigen::Vector3i> key(nr);
    Eigen::Vector3i lo = Eigen::Vector3i::Constant(INT_MAX), hi = -lo;
    for (int i = 0; i < nr; ++i) {
      key[i] = (m.X.col(i).cwiseQuotient(F.h) - Eigen::Vector3d::Constant(0.5))
                   .array()
                   .round()
                   .cast<int>();
      lo = lo.cwiseMin(key[i]);
      hi = hi.cwiseMax(key[i]);
    }
    std::array<int, 3> thin = {0, 1, 2};  // axes by extent, thinnest first
    std::sort(thin.begin(), thin.end(),
              [&](int p, int q) { return hi[p] - lo[p] < hi[q] - lo[q]; });
    std::unique_ptr<Model> cm, lifted_full;
    Eigen::Vector3i f;
    std::unique_ptr<KeyIndex> id;
    std::vector<Eigen::Vector3i> parent(nr), coarse_key;
    std::vector<int> cidx(nr);  // the coarse site of each real fine particle
    // attempts: full coarsening, accepted if few of its moment matrices need lifting; then
    // keeping the thinnest one or two axes with strict moment matrices (a plate two particles
    // thick); last, full coarsening with lifted ones (a perforated form has thin parts
    // everywhere, and without a coarse level the cycle is a mere smoother)
    const int attempts = o.regularise_moments ? 4 : 3;
    for (int attempt = 0; attempt < attempts && !cm; ++attempt) {
      const int keep = attempt % 3;
      f = Eigen::Vector3i::Constant(2);
      for (int k = 0; k < keep; ++k) f[thin[k]] = 1;
      coarse_key.clear();
      Eigen::Vector3i plo, phi;
      for (int a = 0; a < 3; ++a)
        plo[a] = f[a] == 2 ? floor_div2(lo[a]) : lo[a],
        phi[a] = f[a] == 2 ? floor_div2(hi[a]) : hi[a];
      id = std::make_unique<KeyIndex>(plo, phi, nr / f.prod() + 1);
      for (int i = 0; i < nr; ++i) {
        for (int a = 0; a < 3; ++a) parent[i][a] = f[a] == 2 ? floor_div2(key[i][a]) : key[i][a];
        const auto [J, added] = id->emplace(parent[i], static_cast<int>(coarse_key.size()));
        if (added) coarse_key.push_back(parent[i]);
        cidx[i] = J;
      }
      const int nc = static_cast<int>(coarse_key.size());
      if (nc * 2 > nr) {  // not a lattice that coarsens
        if (attempt < 3 && o.regularise_moments) {
          attempt = 2;
          continue;
        }
        break;
      }
      // coarse sites at the centres of their children: (f P + f/2) h per axis
      const Eigen::Vector3d hc = F.h.cwiseProduct(f.cast<double>());
      Eigen::Matrix3Xd Xc(3, nc);
      for (int J = 0; J < nc; ++J)
        Xc.col(J) = (coarse_key[J].cast<double>().array() + 0.5) * hc.array();
      std::vector<std::uint8_t> fixed(nc, 0);
      std::vector<double> share(nc, 0);  // children's stiffness over the coarse cell's volume
      const double child = 1.0 / f.prod();
      for (int i = 0; i < nr; ++i) {
        const int J = cidx[i];
        fixed[J] |= m.fixed[i];
        share[J] += child * (m.scale.empty() ? 1.0 : m.scale[i]);
      }
      // coarse bonds the fine material supports: sites whose children are bonded, or two sites
      // two cells apart whose middle site is bonded to both (a rediscretised level would
      // otherwise bridge holes and slender gaps of a perforated form)
      BuildOptions bo;
      int lifted = 0;
      bo.regularise_moments = o.regularise_moments && (attempt == 0 || attempt == 3);
      bo.lifted = &lifted;
      // conn: each coarse site's bonded coarse sites, sorted (CSR)
      std::vector<int> conn_off, conn;
      const bool reuse = attempt == 3 && lifted_full;  // the first attempt's model, same coarsening
      if (o.connected_bonds && !reuse) {
        // the children of each coarse site (CSR, in fine order), then their bonds' coarse
        // sites, each once (a stamp per coarse site), sorted
        std::vector<int> ch_off(nc + 1, 0), ch(nr);
        for (int i = 0; i < nr; ++i) ++ch_off[cidx[i] + 1];
        for (int J = 0; J < nc; ++J) ch_off[J + 1] += ch_off[J];
        {
          std::vector<int> at(ch_off.begin(), ch_off.end() - 1);
          for (int i = 0; i < nr; ++i) ch[at[cidx[i]]++] = i;
        }
        std::vector<int> stamp(nc, -1);
        conn_off.assign(1, 0);
        for (int I = 0; I < nc; ++I) {
          const std::size_t start = conn.size();
          for (int c = ch_off[I]; c < ch_off[I + 1]; ++c) {
            const int i = ch[c];
            for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
              const int j = m.neighbor[e];
              if (j >= nr) continue;
              const int J = cidx[j];
              if (J != I && stamp[J] != I) stamp[J] = I, conn.push_back(J);
            }
          }
          std::sort(conn.begin() + start, conn.end());
          conn_off.push_back(static_cast<int>(conn.size()));
        }
        bo.keep = [&conn_off, &conn, &coarse_key, &id](int I, int J) {
          auto linked = [&](int a, int b) {
            return std::binary_search(conn.begin() + conn_off[a], conn.begin() + conn_off[a + 1],
                                      b);
          };
          if (linked(I, J)) return true;
          const Eigen::Vector3i d = coarse_key[J] - coarse_key[I];
          if (d[0] % 2 || d[1] % 2 || d[2] % 2) return false;
          const int mid = id->find(coarse_key[I] + d / 2);
          return mid >= 0 && linked(I, mid) && linked(mid, J);
        };
      }
      // a mirrored fine level: where the planes lie on faces or centres of the coarse lattice,
      // the coarse level gets its own mirror images (else none: the planes become free surfaces)
      Mirror cmirror;
      Eigen::Matrix3Xd Xm = Xc;
      bool aligned = m.mirrored();
      for (const MirrorPlane& pl : m.mirror.planes) {
        const double q = 2 * pl.at / hc[pl.axis];
        aligned = aligned && std::abs(q - std::round(q)) < 1e-6;
      }
      if (aligned && !reuse) {
        const MirrorImages mi = mirror_images(Xc, m.mirror.planes, m.re / m.l0 * hc.maxCoeff());
        cmirror.planes = m.mirror.planes;
        cmirror.ghosts = static_cast<int>(mi.source.size());
        cmirror.source = mi.source;
        cmirror.flip = mi.flip;
        Xm.resize(3, nc + cmirror.ghosts);
        Xm << Xc, mi.x;
        fixed.resize(nc + cmirror.ghosts, 0);
        bo.mirror = &cmirror;
        // bonds to images are kept (the children's bonds are not at hand), except where the
        // image's bond is the mirror of a real one: I on every plane that made the image of J
        // is its own image, so I–J' mirrors I–J and must follow its rule (else the body the
        // level stands for is not symmetric, nor is its operator)
        if (bo.keep)
          bo.keep = [nc, &cmirror, &Xc, tol = 1e-6 * hc.minCoeff(), inner = bo.keep](int I, int J) {
            if (I >= nc && J >= nc) return true;
            if (I >= nc) std::swap(I, J);
            if (J < nc) return inner(I, J);
            const int g = J - nc;
            for (const MirrorPlane& pl : cmirror.planes)
              if ((cmirror.flip[g] >> pl.axis & 1) && std::abs(Xc(pl.axis, I) - pl.at) > tol)
                return true;
            return inner(I, cmirror.source[g]);
          };
      }
      try {
        if (reuse)
          cm = std::move(lifted_full);
        else
          cm =
              std::make_unique<Model>(build_model(Xm, hc.maxCoeff(), m.re / m.l0, m.material, fixed,
                                                  Eigen::Matrix3Xd::Zero(3, Xm.cols()), bo));
        if (attempt == 0 && lifted > o.max_lifted_share * nc) {
          lifted_full = std::move(cm);  // a sheet or strand body: semi-coarsening keeps it regular
          continue;
        }
        cm->volume = hc.prod();  // a semi-coarsened cell is not a cube
        for (int g = 0; g < cm->mirror.ghosts; ++g) share.push_back(share[cm->mirror.source[g]]);
        cm->scale = std::move(share);
      } catch (const ModelError&) {
        cm.reset();  // too thin for this coarsening
      }
    }
    if (!cm) break;  // this level is the coarsest
    // a quadratic-fit fine level keeps first-order coarse levels, with their default penalty
    cm->stabilisation = m.quadratic() ? kDefaultStabilisation : m.stabilisation;
    const int nc = cm->n;
    // trilinear prolongation from the coarse cell centres (weights ¾ and ¼ along a coarsened
    // axis, 1 along a kept one), over the coarse sites that exist
    F.p_off.assign(1, 0);
    for (int i = 0; i < m.n; ++i) {
      if (i >= nr) {  // a ghost follows its source
        F.p_off.push_back(static_cast<int>(F.p_idx.size()));
        continue;
      }
      double sum = 0;
      const int start = static_cast<int>(F.p_idx.size());
      for (int c = 0; c < 8; ++c) {
        Eigen::Vector3i q = parent[i];
        double w = 1;
        bool used = true;
        for (int a = 0; a < 3; ++a) {
          const bool side = c >> a & 1;
          if (f[a] == 1) {
            used = used && !side;
            continue;
          }
          if (side) q[a] += key[i][a] - 2 * parent[i][a] ? 1 : -1;
          w *= side ? 0.25 : 0.75;
        }
        if (!used) continue;
        const int J = id->find(q);
        if (J < 0) continue;
        F.p_idx.push_back(J);
        F.p_w.push_back(w);
        sum += w;
      }
      for (size_t e = start; e < F.p_w.size(); ++e) F.p_w[e] = static_cast<float>(F.p_w[e] / sum);
      F.p_off.push_back(static_cast<int>(F.p_idx.size()));
    }
    F.p_idx.shrink_to_fit(), F.p_w.shrink_to_fit();
    F.colours = scatter_colours(F.p_off, F.p_idx);
    F.p_wsum.setZero(nc);
    for (size_t e = 0; e < F.p_idx.size(); ++e) F.p_wsum[F.p_idx[e]] += F.p_w[e];
    const Eigen::Vector3d hc = F.h.cwiseProduct(f.cast<double>());
    const Model* raw = cm.get();
    add_level(raw, std::move(cm));
    levels_.back()->h = hc;
    levels_.back()->hashed = id->hashed();
    levels_.back()->dinv = block_jacobi_inverse(*raw);
  }
  for (size_t l = 1; l < levels_.size(); ++l) {
    levels_[l]->st = make_state(*levels_[l]->m, Motion::statics);
    compute_stress(*levels_[l]->m, levels_[l]->st);
  }

  // λmax(D⁻¹K) at the reference state (the fine level's state is set here): the largest Ritz
  // value of Lanczos in the D inner product, from the coefficients of conjugate gradients
  // preconditioned with D⁻¹ on K x = v: the largest Rayleigh quotient over the Krylov space,
  // never below that of the power iterate of the same start, and much closer to λmax
  const State fine_ref;  // empty: the reference state (the tangent product reads only H)
  fine_state_ = &fine_ref;
  for (size_t l = 0; l < levels_.size(); ++l) {
    Level& L = *levels_[l];
    const int n = L.m->n;
    Eigen::Matrix3Xd& r = L.r;
    Eigen::Matrix3Xd& z = L.d;
    Eigen::Matrix3Xd p(3, n), q(3, n);
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (int i = 0; i < n; ++i)
      r.col(i) = Eigen::Vector3d(std::sin(1.3 * i + 0.2), std::cos(0.7 * i), std::sin(2.9 * i + 1));
    zero_fixed(*L.m, r);
    auto precondition = [&] {
#pragma omp parallel for schedule(static) if (n > kVectorParallelMin)
      for (int i = 0; i < n; ++i) z.col(i) = L.dinv[i] * r.col(i);
      zero_fixed(*L.m, z);
    };
    precondition();
    p = z;
    double rz = (r.array() * z.array()).sum();
    std::vector<double> alpha, beta;  // CG's step lengths and direction updates
    for (int k = 0; k < o.lanczos_steps && rz > 0 && std::isfinite(rz); ++k) {
      product(static_cast<int>(l), p, q);
      const double pq = (p.array() * q.array()).sum();
      if (!(pq > 0)) break;
      alpha.push_back(rz / pq);
      r -= alpha.back() * q;
      precondition();
      const double rz1 = (r.array() * z.array()).sum();
      beta.push_back(rz1 / rz);
      p = z + beta.back() * p;
      rz = rz1;
    }
    // the Lanczos tridiagonal: T_jj = 1/α_j + β_{j−1}/α_{j−1}, T_j,j+1 = √β_j / α_j
    const int k = static_cast<int>(alpha.size());
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    for (int j = 0; j < k; ++j) {
      T(j, j) = 1 / alpha[j] + (j > 0 ? beta[j - 1] / alpha[j - 1] : 0.0);
      if (j + 1 < k) T(j, j + 1) = T(j + 1, j) = std::sqrt(beta[j]) / alpha[j];
    }
    const double est =
        k > 0 ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T, Eigen::EigenvaluesOnly)
                    .eigenvalues()[k - 1]
              : 1.0;
    L.lmax = o.lmax_factor * est;
  }

  // the coarsest level: free-dof numbering and the reference factorisation
  const Model& cm = *levels_.back()->m;
  dof_.assign(3 * cm.n, -1);
  nd_ = 0;
  for (int i = 0; i < cm.n; ++i)
    for (int c = 0; c < 3; ++c)
      if (!(cm.fixed[i] >> c & 1)) dof_[3 * i + c] = nd_++;
  dense_ = cm.n <= 4 * o.coarsest_particles;
  factorise();
  factor_ref_ = factor_;

  // the cycle: automatic takes W where some level is semi-coarsened (a plate or shell)
  bool semi = false;
  for (size_t l = 1; l < levels_.size(); ++l)
    semi = semi || (levels_[l]->h.array() < 1.5 * levels_[l - 1]->h.array()).any();
  w_cycle_ = o.cycle == MultigridCycle::w || (o.cycle == MultigridCycle::automatic && semi);

  // a W-cycle's weights, coarse to fine (each level's estimate uses the finished cycles below
  // it): the coarse correction T = P B R K is K-self-adjoint with eigenvalues μ in [0, μmax],
  // where μmax exceeds 2 wherever the coarse level is softer than the fine one for some mode;
  // the two corrections' (1 − μ)(1 − ω μ) stay below 1 for μ < 1 + 1/ω, so ω = 1 / (1.1 μ̂)
  // (μ̂ a power-iteration estimate of μmax, from below) keeps the cycle positive definite with
  // a wide margin, and ω = 1 where μ̂ is small enough
  for (int l = static_cast<int>(levels_.size()) - 2; l >= 0; --l) {
    Level& F = *levels_[l];
    if (!second_visit(l)) continue;
    Eigen::Matrix3Xd& v = F.d;
    Eigen::Matrix3Xd& w = F.r;       // K v
    Eigen::Matrix3Xd tv(3, F.m->n);  // T v
    for (int i = 0; i < F.m->n; ++i)
      v.col(i) = Eigen::Vector3d(std::cos(0.9 * i + 0.4), std::sin(1.7 * i), std::cos(3.1 * i));
    zero_fixed(*F.m, v);
    v /= v.norm();
    double mu = 0;
    for (int k = 0; k < o.power_iterations; ++k) {
      product(l, v, w);
      const double vkv = (v.array() * w.array()).sum();
      if (!(vkv > 0)) break;
      tv.setZero();
      correct(l, w, tv, 1);
      mu = (w.array() * tv.array()).sum() / vkv;  // vᵀ K T v / vᵀ K v
      v = tv / tv.norm();
    }
    F.omega = std::min(1.0, 1 / (1.1 * mu));
  }
  fine_state_ = nullptr;
}

TangentScratch& Multigrid::fine_scratch() { return levels_[0]->sc; }

MultigridInfo Multigrid::info() const {
  MultigridInfo in;
  for (const auto& L : levels_) in.particles.push_back(L->m->n);
  for (size_t l = 0; l + 1 < levels_.size(); ++l) in.scatter_colours.push_back(levels_[l]->colours);
  for (size_t l = 1; l < levels_.size(); ++l) in.hashed_sites.push_back(levels_[l]->hashed);
  for (const auto& L : levels_) in.lmax.push_back(L->lmax);
  in.dense_coarsest = dense_;
  in.cycle = w_cycle_ ? MultigridCycle::w : MultigridCycle::v;
  for (size_t l = 0; l + 1 < levels_.size(); ++l) in.omega.push_back(levels_[l]->omega);
  return in;
}

void Multigrid::product(int l, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
  Level& L = *levels_[l];
  tangent_product(*L.m, l == 0 ? *fine_state_ : L.st, v, L.sc, out);
  out *= -L.m->volume;
  zero_fixed(*L.m, out);
}

void Multigrid::update(const State& state) {
  fine_state_ = &state;
  const bool reference = state.u.isZero(0.0);
  if (reference && at_reference_) {
    use_ref_ = true;
    return;
  }
  at_reference_ = reference;
  // restrict the displacement level by level: weighted averages of the children (at the
  // reference state, an empty one included, every level's is zero)
  const Eigen::Matrix3Xd* u = &state.u;
  for (size_t l = 1; l < levels_.size(); ++l) {
    const Level& F = *levels_[l - 1];
    Level& C = *levels_[l];
    if (reference) {
      C.st.u.setZero();
    } else {
      restrict_to(F, *u, C.st.u);
      for (int J = 0; J < C.m->real(); ++J) C.st.u.col(J) /= F.p_wsum[J];  // ghosts follow
    }
    compute_stress(*C.m, C.st);
    u = &C.st.u;
  }
  factorise();
  use_ref_ = dense_ && !factor_.definite;
}

void CoarseFactor::compute(const Eigen::MatrixXd& K) {
  ldlt.compute(K);
  const Eigen::VectorXd d = ldlt.vectorD();
  const double top = d.size() ? d.cwiseAbs().maxCoeff() : 0.0;
  dinv.resize(d.size());
  definite = true, dropped = 0;
  for (Eigen::Index k = 0; k < d.size(); ++k) {
    definite = definite && d[k] >= -drop * top && std::isfinite(d[k]);
    const bool keep = d[k] > drop * top;
    dinv[k] = keep ? 1 / d[k] : 0.0;
    dropped += !keep;
  }
}

Eigen::VectorXd CoarseFactor::solve(const Eigen::VectorXd& b) const {
  // x = Pᵀ L⁻ᵀ D⁺ L⁻¹ P b
  Eigen::VectorXd x = ldlt.transpositionsP() * b;
  ldlt.matrixL().solveInPlace(x);
  x = dinv.cwiseProduct(x);
  ldlt.matrixU().solveInPlace(x);
  return ldlt.transpositionsP().transpose() * x;
}

void Multigrid::factorise() {
  const int last = static_cast<int>(levels_.size()) - 1;
  Level& L = *levels_[last];
  if (!dense_) return;
  const int n = L.m->n;
  // assemble the coarsest tangent column by column
  Eigen::MatrixXd K(nd_, nd_);
  Eigen::Matrix3Xd e = Eigen::Matrix3Xd::Zero(3, n), ke(3, n);
  for (int k = 0; k < 3 * n; ++k) {
    if (dof_[k] < 0) continue;
    e.data()[k] = 1;
    product(last, e, ke);
    e.data()[k] = 0;
    for (int q = 0; q < 3 * n; ++q)
      if (dof_[q] >= 0) K(dof_[q], dof_[k]) = ke.data()[q];
  }
  factor_.compute(0.5 * (K + K.transpose()));
}

void Multigrid::coarsest(int l) {
  Level& L = *levels_[l];
  if (!dense_) {  // coarsening stopped early: a longer smoother stands in for the solve
    smooth(l, true, 4 * o_.smoothing_degree);
    return;
  }
  const int n = L.m->n;
  Eigen::VectorXd rhs(nd_);
  for (int q = 0; q < 3 * n; ++q)
    if (dof_[q] >= 0) rhs[dof_[q]] = b(l).data()[q];
  const Eigen::VectorXd sol = (use_ref_ ? factor_ref_ : factor_).solve(rhs);
  L.x.setZero();
  for (int q = 0; q < 3 * n; ++q)
    if (dof_[q] >= 0) L.x.data()[q] = sol[dof_[q]];
}

void Multigrid::smooth(int l, bool from_zero, int degree) {
  Level& L = *levels_[l];
  const Model& m = *L.m;
  Eigen::Matrix3Xd& t = scratch(l);
  if (from_zero) {
    L.x.setZero();
    L.r = b(l);
  } else {
    product(l, L.x, t);
    L.r = b(l) - t;
  }
  const double lmin = L.lmax / o_.smoothing_range;
  const double theta = 0.5 * (L.lmax + lmin), delta = 0.5 * (L.lmax - lmin);
  const double sigma = theta / delta;
  double rho = 1 / sigma;
  auto dinv = [&](const Eigen::Matrix3Xd& in, Eigen::Matrix3Xd& out, double a, double b) {
#pragma omp parallel for schedule(static) if (m.n > kVectorParallelMin)
    for (int i = 0; i < m.n; ++i) out.col(i) = a * out.col(i) + b * (L.dinv[i] * in.col(i));
  };
  dinv(L.r, L.d, 0, 1 / theta);
  for (int k = 0; k < degree; ++k) {
    L.x += L.d;
    const bool last = k + 1 == degree;
    if (last && !from_zero) break;  // the post-smoother needs no final residual
    product(l, L.d, t);
    L.r -= t;
    if (last) break;
    const double rho1 = 1 / (2 * sigma - rho);
    dinv(L.r, L.d, rho1 * rho, 2 * rho1 / delta);
    rho = rho1;
  }
  zero_fixed(m, L.x);
}

void Multigrid::cycle(int l) {
  const int last = static_cast<int>(levels_.size()) - 1;
  if (l == last) {
    coarsest(l);
    return;
  }
  Level& F = *levels_[l];
  const int degree = l == 0 ? o_.fine_smoothing_degree : o_.smoothing_degree;
  smooth(l, true, degree);
  correct(l, F.r, F.x, 1);
  if (second_visit(l)) {
    // a W-cycle's second coarse correction, on the residual the first one left, weighted by ω:
    // the correction's error operator is then (I − ω T)(I − T), T = P B R K
    product(l, F.x, scratch(l));
    F.r = b(l) - scratch(l);
    correct(l, F.r, F.x, F.omega);
  }
  smooth(l, false, degree);
}

void Multigrid::correct(int l, const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& x, double weight) {
  Level& F = *levels_[l];
  Level& C = *levels_[l + 1];
  // restrict the residual
  restrict_to(F, r, C.b);
  zero_fixed(*C.m, C.b);
  cycle(l + 1);
  // prolong the correction
#pragma omp parallel for schedule(static) if (F.m->n > kVectorParallelMin)
  for (int i = 0; i < F.m->n; ++i) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int e = F.p_off[i]; e < F.p_off[i + 1]; ++e) s += double(F.p_w[e]) * C.x.col(F.p_idx[e]);
    x.col(i) += weight * s;
  }
  zero_fixed(*F.m, x);
}

bool Multigrid::second_visit(int l) const {
  const int last = static_cast<int>(levels_.size()) - 1;
  return w_cycle_ && (l + 1 < last || !dense_);
}

const Eigen::Matrix3Xd& Multigrid::b(int l) const { return l == 0 ? *fine_b_ : levels_[l]->b; }

Eigen::Matrix3Xd& Multigrid::scratch(int l) { return l == 0 ? *fine_t_ : levels_[l]->t; }

void Multigrid::apply(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z, Eigen::Matrix3Xd& work) {
  const int n = levels_[0]->m->n;
  assert(r.cols() == n);
  z.resize(3, n);
  work.resize(3, n);
  // no fine-level copies: r is the right-hand side, z the iterate, work the products' scratch
  fine_b_ = &r, fine_t_ = &work;
  levels_[0]->x.swap(z);
  cycle(0);
  levels_[0]->x.swap(z);
  fine_b_ = nullptr, fine_t_ = nullptr;
}

}  // namespace hmps::solver
