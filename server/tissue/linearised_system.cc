#include "server/tissue/linearised_system.h"

#include <Eigen/LU>

#include "server/tissue/coarse_space.h"

#include <cmath>

namespace hvss::tissue {
namespace {

// m += g g^T, upper triangle only (mirrored when the diagonal is inverted).
inline void add_outer_upper(Eigen::Matrix3d& m, const Eigen::Vector3d& g, double s) {
  const Eigen::Vector3d sg = s * g;
  m(0, 0) += sg[0] * g[0];
  m(0, 1) += sg[0] * g[1];
  m(0, 2) += sg[0] * g[2];
  m(1, 1) += sg[1] * g[1];
  m(1, 2) += sg[1] * g[2];
  m(2, 2) += sg[2] * g[2];
}

// The upper triangle of a symmetric 3x3 block in scalars: a Matrix3d temporary for an edge's
// block costs a store-forwarding stall per edge (measured).
struct UpperTriangle {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  void operator+=(const UpperTriangle& o) {
    xx += o.xx;
    xy += o.xy;
    xz += o.xz;
    yy += o.yy;
    yz += o.yz;
    zz += o.zz;
  }
  void add_to(Eigen::Matrix3d& m) const {
    m(0, 0) += xx;
    m(0, 1) += xy;
    m(0, 2) += xz;
    m(1, 1) += yy;
    m(1, 2) += yz;
    m(2, 2) += zz;
  }
};

// [[gnu::flatten]] on the per-step loops: GCC with AVX (HVSS_NATIVE_ARCH) leaves Eigen's 3-vector
// "y += s * g" out of line otherwise, a call per node per constraint (9 % of a mass-point kidney
// step under perf; docs/PERFORMANCE.md). Flattening inlines everything these loops call
// whose body is visible (Eigen's kernels, the constraints' evaluate()).
//
// store(c, nodes, scaled gradients) writes row c of the product's cache.
template <class Constraint, std::size_t N = Constraint::kNodes, class Store>
[[gnu::flatten]] void linearise_family(std::span<const Constraint> cs, IndexList which,
                                       std::span<const Eigen::Vector3d> x,
                                       std::span<const Eigen::Vector3d> v, SystemCoefficients coef,
                                       std::span<Eigen::Vector3d> f, std::span<Eigen::Vector3d> kv,
                                       std::span<Eigen::Matrix3d> diag, Store&& store) {
  std::array<Eigen::Vector3d, N> g;
  const bool want_kv = !kv.empty();
  for (std::size_t c = 0; c < which.size(); ++c) {
    const Constraint& k = cs[static_cast<std::size_t>(which[c])];
    const double value = k.evaluate(x, g);
    double rate = 0;
    for (std::size_t a = 0; a < N; ++a) rate += g[a].dot(v[k.nodes[a]]);
    const double s = -k.stiffness * value - k.damping * rate;
    const double a_c = coef.damping * k.damping + coef.stiffness * k.stiffness;
    for (std::size_t a = 0; a < N; ++a) {
      const mesh::Index i = k.nodes[a];
      f[i] += s * g[a];
      if (want_kv) kv[i] += (k.stiffness * rate) * g[a];
      add_outer_upper(diag[i], g[a], a_c);
    }
    const double root = std::sqrt(a_c);
    for (Eigen::Vector3d& ga : g) ga *= root;
    store(c, k.nodes, g);
  }
}

}  // namespace

void LinearisedSystem::linearise(const ConstraintSet& cs, std::span<const Eigen::Vector3d> x,
                                 std::span<const Eigen::Vector3d> v, std::span<const double> mass,
                                 std::span<const std::uint8_t> fixed, SystemCoefficients coef,
                                 std::span<Eigen::Vector3d> f, std::span<Eigen::Vector3d> kv,
                                 std::span<const ExternalStiffness> external) {
  linearise(cs, x, v, mass, cs.everything(fixed), coef, f, kv, external);
}

[[gnu::flatten]] void LinearisedSystem::linearise(
    const ConstraintSet& cs, std::span<const Eigen::Vector3d> x, std::span<const Eigen::Vector3d> v,
    std::span<const double> mass, const ActiveSet& active, SystemCoefficients coef,
    std::span<Eigen::Vector3d> f, std::span<Eigen::Vector3d> kv,
    std::span<const ExternalStiffness> external) {
  const std::size_t n = x.size();
  mass_.resize(n);
  for (std::size_t i = 0; i < n; ++i) mass_[i] = coef.mass * mass[i];
  fixed_.assign(active.frozen.begin(), active.frozen.end());
  inv_diag_.assign(n, Eigen::Matrix3d::Zero());
  const bool want_kv = !kv.empty();

  // Edges come sorted by their first node (model_builder.cc): node i's force, K v and diagonal
  // block are summed in registers over its run of rows and stored once (see apply()).
  distance_.resize(active.distance.size());
  std::array<Eigen::Vector3d, 2> g;
  for (std::size_t c = 0; c < active.distance.size();) {
    const mesh::Index i = cs.distance[static_cast<std::size_t>(active.distance[c])].nodes[0];
    Eigen::Vector3d fi = Eigen::Vector3d::Zero(), kvi = Eigen::Vector3d::Zero();
    UpperTriangle di;
    for (; c < active.distance.size(); ++c) {
      const DistanceConstraint& k = cs.distance[static_cast<std::size_t>(active.distance[c])];
      if (k.nodes[0] != i) break;
      const mesh::Index j = k.nodes[1];
      const double value = k.evaluate(x, g);
      const Eigen::Vector3d dv = v[j] - v[i];
      const double rate = g[1].dot(dv);
      const Eigen::Vector3d force = (-k.stiffness * value - k.damping * rate) * g[1];
      f[j] += force;
      fi -= force;
      const double inv_rest2 = 1.0 / (k.rest * k.rest);
      const double curvature = k.stretched_curvature(value);
      DistanceRow& row = distance_[c];
      row.i = i;
      row.j = j;
      row.n = g[1] * k.rest;  // unit (or zero for a collapsed edge)
      row.alpha = (coef.damping * k.damping + coef.stiffness * k.stiffness) * inv_rest2;
      row.curvature = coef.stiffness * curvature;
      if (want_kv) {
        // K dv = k/L0^2 n (n.dv) + curvature (I - n n^T) dv, with rate = (n.dv)/L0.
        const double ndv = rate * k.rest;
        const Eigen::Vector3d out =
            (k.stiffness * inv_rest2 * ndv) * row.n + curvature * (dv - ndv * row.n);
        kv[j] += out;
        kvi -= out;
      }
      // Both ends get the block (alpha - curvature) n n^T + curvature I.
      const double q = row.alpha - row.curvature;
      const double n0 = row.n[0], n1 = row.n[1], n2 = row.n[2];
      const UpperTriangle block{
          q * n0 * n0 + row.curvature, q * n0 * n1, q * n0 * n2,
          q * n1 * n1 + row.curvature, q * n1 * n2, q * n2 * n2 + row.curvature};
      block.add_to(inv_diag_[j]);
      di += block;
    }
    f[i] += fi;
    if (want_kv) kv[i] += kvi;
    di.add_to(inv_diag_[i]);
  }
  area_.resize(active.area.size());
  linearise_family<AreaConstraint>(cs.area, active.area, x, v, coef, f, kv, inv_diag_,
                                   [&](std::size_t c, const std::array<mesh::Index, 3>& nodes,
                                       const std::array<Eigen::Vector3d, 3>& g) {
                                     area_[c] = {nodes, g};
                                   });
  volume_.resize(active.volume.size());
  linearise_family<VolumeConstraint>(cs.volume, active.volume, x, v, coef, f, kv, inv_diag_,
                                     [&](std::size_t c, const std::array<mesh::Index, 4>& nodes,
                                         const std::array<Eigen::Vector3d, 4>& g) {
                                       volume_[c] = {nodes, {g[1], g[2], g[3]}};
                                     });

  bindings_.resize(active.bindings.size());
  for (std::size_t c = 0; c < active.bindings.size(); ++c) {
    const BindingSpring& b = cs.bindings[static_cast<std::size_t>(active.bindings[c])];
    const Eigen::Vector3d d = b.offset(x);
    const Eigen::Vector3d rel = b.offset(v);
    const Eigen::Vector3d force = -b.stiffness * d - b.damping * rel;
    BindingRow& row = bindings_[c];
    row.nodes = {b.node, b.tet[0], b.tet[1], b.tet[2], b.tet[3]};
    row.c = {1, -b.weights[0], -b.weights[1], -b.weights[2], -b.weights[3]};
    row.s = coef.damping * b.damping + coef.stiffness * b.stiffness;
    for (int a = 0; a < 5; ++a) {
      f[row.nodes[a]] += row.c[a] * force;
      if (want_kv) kv[row.nodes[a]] += (row.c[a] * b.stiffness) * rel;
      inv_diag_[row.nodes[a]].diagonal().array() += row.s * row.c[a] * row.c[a];
    }
  }

  // The rotation pass first: one element's polar extraction is a chain of dependent operations
  // (two divisions, a square root), and a loop of only those lets the processor overlap
  // elements; then everything else four elements at a time (corotational_rows.h).
  for (std::size_t c = 0; c < active.corotational.size(); ++c) {
    cs.corotational[static_cast<std::size_t>(active.corotational[c])].update_rotation(x);
  }
  corotational_.linearise(cs.corotational, active.corotational, x, v, coef, f, kv, inv_diag_);

  external_.assign(external.begin(), external.end());
  for (ExternalStiffness& e : external_) {
    const auto i = static_cast<std::size_t>(e.node);
    if (want_kv) kv[i] += e.stiffness * v[i];
    e.stiffness *= coef.stiffness;
    // inv_diag_ holds only the upper triangle until it is mirrored below; e.stiffness is
    // symmetric, so adding it whole and mirroring the upper part is the same.
    inv_diag_[i] += e.stiffness;
  }

  for (std::size_t i = 0; i < n; ++i) {
    if (fixed_[i]) {
      inv_diag_[i].setZero();
      if (want_kv) kv[i].setZero();
      continue;
    }
    Eigen::Matrix3d& m = inv_diag_[i];
    m.diagonal().array() += mass_[i];
    m(1, 0) = m(0, 1);
    m(2, 0) = m(0, 2);
    m(2, 1) = m(1, 2);
    // Positive definite whenever the node has mass (the builder guarantees it for free nodes).
    m = m.inverse().eval();
  }
}

[[gnu::flatten]] void LinearisedSystem::apply(std::span<const Eigen::Vector3d> p,
                                              std::span<Eigen::Vector3d> y) const {
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = mass_[i] * p[i];
  // The edges come sorted by their first node (model_builder.cc), ~6 to a node: that node's sum
  // stays in a register over its run of rows and is stored once, so a row does not wait for the
  // previous row's store to node i. Any order is correct; runs are then just shorter.
  for (std::size_t c = 0; c < distance_.size();) {
    const mesh::Index i = distance_[c].i;
    const Eigen::Vector3d pi = p[i];
    Eigen::Vector3d yi = Eigen::Vector3d::Zero();
    for (; c < distance_.size() && distance_[c].i == i; ++c) {
      const DistanceRow& r = distance_[c];
      const Eigen::Vector3d dp = p[r.j] - pi;
      const double t = r.n.dot(dp);
      // alpha n n^T dp + curvature (I - n n^T) dp
      const Eigen::Vector3d out = ((r.alpha - r.curvature) * t) * r.n + r.curvature * dp;
      y[r.j] += out;
      yi -= out;
    }
    y[i] += yi;
  }
  for (const Row<3>& r : area_) {
    const double s =
        r.g[0].dot(p[r.nodes[0]]) + r.g[1].dot(p[r.nodes[1]]) + r.g[2].dot(p[r.nodes[2]]);
    for (int a = 0; a < 3; ++a) y[r.nodes[a]] += s * r.g[a];
  }
  for (const VolumeRow& r : volume_) {
    // sum_a g_a . p_a with g_0 = -(g_1 + g_2 + g_3): sum_{a>0} g_a . (p_a - p_0).
    const Eigen::Vector3d& p0 = p[r.nodes[0]];
    const double s = r.g[0].dot(p[r.nodes[1]] - p0) + r.g[1].dot(p[r.nodes[2]] - p0) +
                     r.g[2].dot(p[r.nodes[3]] - p0);
    const Eigen::Vector3d o1 = s * r.g[0], o2 = s * r.g[1], o3 = s * r.g[2];
    y[r.nodes[0]] -= o1 + o2 + o3;
    y[r.nodes[1]] += o1;
    y[r.nodes[2]] += o2;
    y[r.nodes[3]] += o3;
  }
  for (const BindingRow& r : bindings_) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int a = 0; a < 5; ++a) d += r.c[a] * p[r.nodes[a]];
    d *= r.s;
    for (int a = 0; a < 5; ++a) y[r.nodes[a]] += r.c[a] * d;
  }
  corotational_.add_product(p, y);
  for (const ExternalStiffness& e : external_) y[e.node] += e.stiffness * p[e.node];
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (fixed_[i]) y[i].setZero();
  }
}

namespace {

// The six rank-one rows of a corotational row: K_w / scale^2 = sum_m kappa_m g_m g_m^T with the
// linear strain eps(H) = sym(sum_j p_j c_j^T) projected on an orthonormal basis E_m of the
// symmetric matrices, eps:E_m = sum_j p_j . (E_m c_j), and the isotropic elasticity
// 2 eps:eps + ratio tr(eps)^2 diagonal in it: kappa = 2 on the five deviatoric E_m,
// 2 + 3 ratio on E = I / sqrt(3). calls visit(nodes, g) with g_j = sqrt(kappa_m) E_m c_j.
template <class Row, class Visit>
void corotational_rank_one_rows(const Row& r, Visit&& visit) {
  static const std::array<Eigen::Matrix3d, 6> basis = [] {
    std::array<Eigen::Matrix3d, 6> e;
    const double s2 = std::sqrt(0.5), s3 = std::sqrt(1.0 / 3), s6 = std::sqrt(1.0 / 6);
    e[0] << 0, s2, 0, s2, 0, 0, 0, 0, 0;
    e[1] << 0, 0, s2, 0, 0, 0, s2, 0, 0;
    e[2] << 0, 0, 0, 0, 0, s2, 0, s2, 0;
    e[3] << s2, 0, 0, 0, -s2, 0, 0, 0, 0;
    e[4] << s6, 0, 0, 0, s6, 0, 0, 0, -2 * s6;
    e[5] = s3 * Eigen::Matrix3d::Identity();
    return e;
  }();
  for (int m = 0; m < 6; ++m) {
    const double k = std::sqrt(m < 5 ? 2.0 : 2.0 + 3.0 * r.ratio);
    std::array<Eigen::Vector3d, 4> g;
    g[0].setZero();
    for (int j = 0; j < 3; ++j) {
      g[j + 1] = k * (basis[m] * r.c[j]);
      g[0] -= g[j + 1];
    }
    visit(r.nodes, g);
  }
}

// Accumulates rank-one rows w w^T of A into P^T A P: w has entries g_a on nodes a; its coarse
// image has, per aggregate k, u_k = sum_{a in k} [g_a; arm_a x g_a] (translation; rotation).
class GalerkinAccumulator {
 public:
  GalerkinAccumulator(std::span<const int> aggregate_of, std::span<const Eigen::Vector3d> arm,
                      CoarseBlocks& out)
      : agg_(aggregate_of), arm_(arm), out_(out) {}

  template <std::size_t N>
  void add(const std::array<mesh::Index, N>& nodes, const std::array<Eigen::Vector3d, N>& g) {
    std::array<int, N> key;
    std::array<Eigen::Matrix<double, 6, 1>, N> u;
    std::size_t count = 0;
    for (std::size_t a = 0; a < N; ++a) {
      const int k = agg_[nodes[a]];
      if (k < 0) continue;
      std::size_t slot = 0;
      while (slot < count && key[slot] != k) ++slot;
      if (slot == count) {
        key[count] = k;
        u[count].setZero();
        ++count;
      }
      u[slot].template head<3>() += g[a];
      u[slot].template tail<3>() += arm_[nodes[a]].cross(g[a]);
    }
    // One aggregate and every node free: a rigid-invariant row, zero up to rounding.
    if (count == 0 || (count == 1 && all_free(nodes))) return;
    // Fixed-size blocks: a dynamic-size outer product here allocated a temporary per pair (the
    // FEM tier adds six rows per element, which made the refresh steps its p99).
    for (std::size_t s = 0; s < count; ++s) {
      out_.at(key[s], key[s]).noalias() += u[s] * u[s].transpose();
      for (std::size_t t = s + 1; t < count; ++t) {
        if (key[s] < key[t]) {
          out_.at(key[s], key[t]).noalias() += u[s] * u[t].transpose();
        } else {
          out_.at(key[t], key[s]).noalias() += u[t] * u[s].transpose();
        }
      }
    }
  }
  // A single-node block B (mass, external stiffness): P_i^T B P_i.
  void add_node(mesh::Index i, const Eigen::Matrix3d& b) {
    const int k = agg_[i];
    if (k < 0) return;
    Eigen::Matrix<double, 3, 6> p;
    p.leftCols<3>().setIdentity();
    // P_i maps (t, w) to t + w x arm = t - [arm]x w.
    const Eigen::Vector3d& r = arm_[i];
    p.rightCols<3>() << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;
    out_.at(k, k).noalias() += p.transpose() * b * p;
  }

 private:
  template <std::size_t N>
  bool all_free(const std::array<mesh::Index, N>& nodes) const {
    for (auto i : nodes) {
      if (agg_[i] < 0) return false;
    }
    return true;
  }
  std::span<const int> agg_;
  std::span<const Eigen::Vector3d> arm_;
  CoarseBlocks& out_;
};

}  // namespace

Eigen::SparseMatrix<double> LinearisedSystem::galerkin(const CoarseSpace& coarse) const {
  CoarseBlocks out(coarse.aggregate_count());
  add_galerkin(coarse.aggregate_of(), coarse.arms(), 0, 1, out);
  return out.matrix(coarse.per_aggregate());
}

void LinearisedSystem::add_galerkin(std::span<const int> agg, std::span<const Eigen::Vector3d> arm,
                                    int part, int parts, CoarseBlocks& out) const {
  GalerkinAccumulator acc(agg, arm, out);
  const auto first = static_cast<std::size_t>(part), stride = static_cast<std::size_t>(parts);
  for (std::size_t i = first; i < mass_.size(); i += stride) {
    if (!fixed_[i])
      acc.add_node(static_cast<mesh::Index>(i), mass_[i] * Eigen::Matrix3d::Identity());
  }
  for (std::size_t k = first; k < external_.size(); k += stride) {
    acc.add_node(external_[k].node, external_[k].stiffness);
  }
  for (std::size_t k = first; k < distance_.size(); k += stride) {
    const DistanceRow& r = distance_[k];
    // alpha n n^T + curvature (I - n n^T) on p_j - p_i: rank-one rows along n and, when the edge
    // is stretched, along two directions normal to it.
    const std::array<mesh::Index, 2> nodes{r.i, r.j};
    const double sa = std::sqrt(r.alpha);
    acc.add(nodes, std::array<Eigen::Vector3d, 2>{-sa * r.n, sa * r.n});
    if (r.curvature > 0) {
      const Eigen::Vector3d t1 = r.n.unitOrthogonal(), t2 = r.n.cross(t1);
      const double sc = std::sqrt(r.curvature);
      acc.add(nodes, std::array<Eigen::Vector3d, 2>{-sc * t1, sc * t1});
      acc.add(nodes, std::array<Eigen::Vector3d, 2>{-sc * t2, sc * t2});
    }
  }
  for (std::size_t k = first; k < area_.size(); k += stride) acc.add(area_[k].nodes, area_[k].g);
  for (std::size_t k = first; k < volume_.size(); k += stride) {
    const VolumeRow& r = volume_[k];
    acc.add(r.nodes,
            std::array<Eigen::Vector3d, 4>{-(r.g[0] + r.g[1] + r.g[2]), r.g[0], r.g[1], r.g[2]});
  }
  for (std::size_t k = first; k < bindings_.size(); k += stride) {
    const BindingRow& r = bindings_[k];
    const double ss = std::sqrt(r.s);
    for (int axis = 0; axis < 3; ++axis) {
      std::array<Eigen::Vector3d, 5> g;
      for (int a = 0; a < 5; ++a) g[a] = ss * r.c[a] * Eigen::Vector3d::Unit(axis);
      acc.add(r.nodes, g);
    }
  }
  for (std::size_t e = first; e < corotational_.size(); e += stride) {
    const CorotationalRow r = corotational_.row(e);
    // Inside one aggregate with every node free: all six rows are skipped by add(); skip the
    // element before building them (most elements; building them costs 6 % of an FEM kidney
    // step).
    const int k = agg[r.nodes[0]];
    if (k >= 0 && agg[r.nodes[1]] == k && agg[r.nodes[2]] == k && agg[r.nodes[3]] == k) continue;
    corotational_rank_one_rows(
        r, [&](const std::array<mesh::Index, 4>& nodes, const std::array<Eigen::Vector3d, 4>& g) {
          acc.add(nodes, g);
        });
  }
}

Eigen::SparseMatrix<double> LinearisedSystem::assembled() const {
  const std::size_t n = mass_.size();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(9 * (n + 16 * corotational_.size() + 4 * distance_.size() + 9 * area_.size() +
                 16 * volume_.size()) +
            3 * 25 * bindings_.size());
  // Block (i, j) += b; frozen rows and columns are dropped (the filter of Baraff & Witkin).
  auto add = [&](mesh::Index i, mesh::Index j, const Eigen::Matrix3d& b) {
    if (fixed_[i] || fixed_[j]) return;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t.emplace_back(3 * i + r, 3 * j + c, b(r, c));
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<mesh::Index>(i);
    if (!fixed_[i]) {
      add(k, k, mass_[i] * Eigen::Matrix3d::Identity());
      continue;
    }
    for (int r = 0; r < 3; ++r) t.emplace_back(3 * k + r, 3 * k + r, 1.0);
  }
  for (const ExternalStiffness& e : external_) add(e.node, e.node, e.stiffness);
  for (const DistanceRow& r : distance_) {
    const Eigen::Matrix3d b =
        (r.alpha - r.curvature) * r.n * r.n.transpose() + r.curvature * Eigen::Matrix3d::Identity();
    add(r.i, r.i, b);
    add(r.j, r.j, b);
    add(r.i, r.j, -b);
    add(r.j, r.i, -b);
  }
  auto rank_one = [&](const auto& nodes, const auto& g) {
    for (std::size_t a = 0; a < nodes.size(); ++a) {
      for (std::size_t b = 0; b < nodes.size(); ++b)
        add(nodes[a], nodes[b], g[a] * g[b].transpose());
    }
  };
  for (const Row<3>& r : area_) rank_one(r.nodes, r.g);
  for (const VolumeRow& r : volume_) {
    rank_one(r.nodes,
             std::array<Eigen::Vector3d, 4>{-(r.g[0] + r.g[1] + r.g[2]), r.g[0], r.g[1], r.g[2]});
  }
  for (const BindingRow& r : bindings_) {
    for (int a = 0; a < 5; ++a) {
      for (int b = 0; b < 5; ++b) {
        add(r.nodes[a], r.nodes[b], (r.s * r.c[a] * r.c[b]) * Eigen::Matrix3d::Identity());
      }
    }
  }
  for (std::size_t e = 0; e < corotational_.size(); ++e) {
    const CorotationalRow r = corotational_.row(e);
    // Block (a, b) of the warped stiffness (corotational_tet.h): (c_a . c_b) I + c_b c_a^T +
    // ratio c_a c_b^T.
    const std::array<Eigen::Vector3d, 4> c{-(r.c[0] + r.c[1] + r.c[2]), r.c[0], r.c[1], r.c[2]};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        const Eigen::Matrix3d k = c[a].dot(c[b]) * Eigen::Matrix3d::Identity() +
                                  c[b] * c[a].transpose() + r.ratio * c[a] * c[b].transpose();
        add(r.nodes[a], r.nodes[b], k);
      }
    }
  }
  const auto dofs = static_cast<Eigen::Index>(3 * n);
  Eigen::SparseMatrix<double> out(dofs, dofs);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

void LinearisedSystem::gershgorin_rows(std::span<const double> w, std::span<double> row) const {
  for (std::size_t i = 0; i < row.size(); ++i) row[i] = mass_[i] * w[i] * w[i];
  for (const DistanceRow& r : distance_) {
    // All four blocks are +-(alpha n n^T + curvature (I - n n^T)): norm max(alpha, curvature).
    const double b = std::max(r.alpha, r.curvature);
    const double s = w[r.i] + w[r.j];
    row[r.i] += b * w[r.i] * s;
    row[r.j] += b * w[r.j] * s;
  }
  auto rank_one = [&](const auto& r) {
    double sum = 0;
    for (std::size_t a = 0; a < r.nodes.size(); ++a) sum += r.g[a].norm() * w[r.nodes[a]];
    for (std::size_t a = 0; a < r.nodes.size(); ++a) {
      row[r.nodes[a]] += r.g[a].norm() * w[r.nodes[a]] * sum;
    }
  };
  for (const auto& r : area_) rank_one(r);
  for (const VolumeRow& vr : volume_) {
    Row<4> r;
    r.nodes = vr.nodes;
    r.g = {-(vr.g[0] + vr.g[1] + vr.g[2]), vr.g[0], vr.g[1], vr.g[2]};
    rank_one(r);
  }
  for (const BindingRow& r : bindings_) {
    double sum = 0;
    for (int a = 0; a < 5; ++a) sum += std::abs(r.c[a]) * w[r.nodes[a]];
    for (int a = 0; a < 5; ++a) row[r.nodes[a]] += r.s * std::abs(r.c[a]) * w[r.nodes[a]] * sum;
  }
  for (std::size_t e = 0; e < corotational_.size(); ++e) {
    const CorotationalRow cr = corotational_.row(e);
    corotational_rank_one_rows(
        cr, [&](const std::array<mesh::Index, 4>& nodes, const std::array<Eigen::Vector3d, 4>& g) {
          Row<4> r;
          r.nodes = nodes;
          r.g = g;
          rank_one(r);
        });
  }
}

}  // namespace hvss::tissue
