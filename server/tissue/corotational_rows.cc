#include "server/tissue/corotational_rows.h"

#include <algorithm>
#include <cmath>

namespace hvss::tissue {
namespace {

using Lanes = std::array<double, CorotationalRows::kLanes>;

}  // namespace

void CorotationalRows::resize(std::size_t n) {
  // No zero fill: linearise() writes every lane of every pack, padding included. Clearing the
  // ~0.7 MB of the kidney's packs every step would be a second pass over them.
  size_ = n;
  packs_.resize((n + kLanes - 1) / kLanes);
}

CorotationalRow CorotationalRows::row(std::size_t e) const {
  const Pack& k = packs_[e / kLanes];
  const std::size_t l = e % kLanes;
  CorotationalRow r;
  for (std::size_t a = 0; a < 4; ++a) r.nodes[a] = k.nodes[a][l];
  for (std::size_t j = 0; j < 3; ++j) {
    for (std::size_t axis = 0; axis < 3; ++axis) r.c[j][axis] = k.c[3 * j + axis][l];
  }
  r.ratio = k.ratio[l];
  return r;
}

// Lane l of pack k is element which[kLanes k + l]. Corotational_tet.h has the algebra: F = sum_j
// (x_j - x_0) b_j^T, S = R^T F, eps = sym(S) - I, sigma = 2 mu eps + lambda tr(eps) I, P = R sigma,
// c_j = R b_j; the elastic force on node j is -V0 P b_j, the damping force -damping_s (K_w v)_j
// with (K_w v)_j = V0 (mu (H + H^T) + lambda tr(H) I) c_j, H = sum_j (v_j - v_0) c_j^T; node 0
// takes minus the sum. The row is c scaled by sqrt(V0 mu (c_d damping_s + c_k)), and node a's
// diagonal block |c_a|^2 I + (1 + ratio) c_a c_a^T.
[[gnu::flatten]] void CorotationalRows::linearise(
    std::span<const CorotationalTet> tets, IndexList which, std::span<const Eigen::Vector3d> x,
    std::span<const Eigen::Vector3d> v, SystemCoefficients coef, std::span<Eigen::Vector3d> f,
    std::span<Eigen::Vector3d> kv, std::span<Eigen::Matrix3d> diag) {
  resize(which.size());
  const bool want_kv = !kv.empty();
  for (std::size_t pk = 0; pk < packs_.size(); ++pk) {
    Pack& k = packs_[pk];
    const std::size_t first = pk * kLanes;
    const std::size_t lanes = std::min(kLanes, size_ - first);
    // The gather. Padding lanes repeat the last element (finite arithmetic, never scattered).
    alignas(32) std::array<Lanes, 9> dx, dv, b, r;  // [3 j + axis], r[3 row + col]
    alignas(32) Lanes volume, mu, lambda, damping, scale;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const CorotationalTet& t =
          tets[static_cast<std::size_t>(which[first + std::min(l, lanes - 1)])];
      const Eigen::Vector3d& x0 = x[static_cast<std::size_t>(t.nodes[0])];
      const Eigen::Vector3d& v0 = v[static_cast<std::size_t>(t.nodes[0])];
      for (std::size_t j = 0; j < 3; ++j) {
        const auto i = static_cast<std::size_t>(t.nodes[j + 1]);
        for (std::size_t axis = 0; axis < 3; ++axis) {
          dx[3 * j + axis][l] = x[i][axis] - x0[axis];
          dv[3 * j + axis][l] = v[i][axis] - v0[axis];
          b[3 * j + axis][l] = t.b[j][axis];
          r[3 * j + axis][l] =
              t.warm.r(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(axis));
        }
      }
      volume[l] = t.volume;
      mu[l] = t.mu;
      lambda[l] = t.lambda;
      damping[l] = t.damping;
      // Scalar: std::sqrt may set errno, which keeps the lane loop below from vectorising.
      scale[l] = std::sqrt(t.volume * t.mu * (coef.damping * t.damping + coef.stiffness));
      if (l < lanes) {
        for (std::size_t a = 0; a < 4; ++a) k.nodes[a][l] = t.nodes[a];
      }
    }
    // The algebra, one instruction per operation for the four lanes.
    alignas(32) std::array<Lanes, 12> fo, kvo;  // [3 a + axis], a = node 0..3
    alignas(32) std::array<Lanes, 24> dg;       // [6 a + (00, 01, 02, 11, 12, 22)]
#pragma GCC ivdep
    for (std::size_t l = 0; l < kLanes; ++l) {
      double fm[3][3], rm[3][3];
      for (std::size_t p = 0; p < 3; ++p) {
        for (std::size_t q = 0; q < 3; ++q) {
          fm[p][q] = dx[p][l] * b[q][l] + dx[3 + p][l] * b[3 + q][l] + dx[6 + p][l] * b[6 + q][l];
          rm[p][q] = r[3 * p + q][l];
        }
      }
      double s[3][3];
      for (std::size_t p = 0; p < 3; ++p) {
        for (std::size_t q = 0; q < 3; ++q) {
          s[p][q] = rm[0][p] * fm[0][q] + rm[1][p] * fm[1][q] + rm[2][p] * fm[2][q];
        }
      }
      const double e00 = s[0][0] - 1, e11 = s[1][1] - 1, e22 = s[2][2] - 1;
      const double e01 = 0.5 * (s[0][1] + s[1][0]), e02 = 0.5 * (s[0][2] + s[2][0]),
                   e12 = 0.5 * (s[1][2] + s[2][1]);
      const double two_mu = 2 * mu[l], lam_tr = lambda[l] * (e00 + e11 + e22);
      const double sg[3][3] = {{two_mu * e00 + lam_tr, two_mu * e01, two_mu * e02},
                               {two_mu * e01, two_mu * e11 + lam_tr, two_mu * e12},
                               {two_mu * e02, two_mu * e12, two_mu * e22 + lam_tr}};
      double pm[3][3], c[3][3];  // P = R sigma; c[j] = R b_j
      for (std::size_t p = 0; p < 3; ++p) {
        for (std::size_t q = 0; q < 3; ++q) {
          pm[p][q] = rm[p][0] * sg[0][q] + rm[p][1] * sg[1][q] + rm[p][2] * sg[2][q];
          c[q][p] =
              rm[p][0] * b[3 * q][l] + rm[p][1] * b[3 * q + 1][l] + rm[p][2] * b[3 * q + 2][l];
        }
      }
      double h[3][3];  // H = sum_j dv_j c_j^T
      for (std::size_t p = 0; p < 3; ++p) {
        for (std::size_t q = 0; q < 3; ++q) {
          h[p][q] = dv[p][l] * c[0][q] + dv[3 + p][l] * c[1][q] + dv[6 + p][l] * c[2][q];
        }
      }
      const double lam_h = lambda[l] * (h[0][0] + h[1][1] + h[2][2]);
      const double sv[3][3] = {
          {mu[l] * 2 * h[0][0] + lam_h, mu[l] * (h[0][1] + h[1][0]), mu[l] * (h[0][2] + h[2][0])},
          {mu[l] * (h[0][1] + h[1][0]), mu[l] * 2 * h[1][1] + lam_h, mu[l] * (h[1][2] + h[2][1])},
          {mu[l] * (h[0][2] + h[2][0]), mu[l] * (h[1][2] + h[2][1]), mu[l] * 2 * h[2][2] + lam_h}};
      const double ratio = lambda[l] / mu[l];
      double g[4][3];  // the row: scaled c, node 0 first
      for (std::size_t axis = 0; axis < 3; ++axis) {
        fo[axis][l] = 0;
        kvo[axis][l] = 0;
        g[0][axis] = 0;
      }
      for (std::size_t j = 0; j < 3; ++j) {
        for (std::size_t p = 0; p < 3; ++p) {
          const double kj =
              volume[l] * (sv[p][0] * c[j][0] + sv[p][1] * c[j][1] + sv[p][2] * c[j][2]);
          const double pb =
              pm[p][0] * b[3 * j][l] + pm[p][1] * b[3 * j + 1][l] + pm[p][2] * b[3 * j + 2][l];
          const double fj = -volume[l] * pb - damping[l] * kj;
          fo[3 * (j + 1) + p][l] = fj;
          fo[p][l] -= fj;
          kvo[3 * (j + 1) + p][l] = kj;
          kvo[p][l] -= kj;
          g[j + 1][p] = scale[l] * c[j][p];
          g[0][p] -= g[j + 1][p];
          k.c[3 * j + p][l] = g[j + 1][p];
        }
      }
      k.ratio[l] = ratio;
      for (std::size_t a = 0; a < 4; ++a) {
        const double w = 1 + ratio;
        const double n2 = g[a][0] * g[a][0] + g[a][1] * g[a][1] + g[a][2] * g[a][2];
        dg[6 * a][l] = w * g[a][0] * g[a][0] + n2;
        dg[6 * a + 1][l] = w * g[a][0] * g[a][1];
        dg[6 * a + 2][l] = w * g[a][0] * g[a][2];
        dg[6 * a + 3][l] = w * g[a][1] * g[a][1] + n2;
        dg[6 * a + 4][l] = w * g[a][1] * g[a][2];
        dg[6 * a + 5][l] = w * g[a][2] * g[a][2] + n2;
      }
    }
    // The scatter, valid lanes only, in element order.
    for (std::size_t l = 0; l < lanes; ++l) {
      for (std::size_t a = 0; a < 4; ++a) {
        const auto i = static_cast<std::size_t>(k.nodes[a][l]);
        f[i] += Eigen::Vector3d(fo[3 * a][l], fo[3 * a + 1][l], fo[3 * a + 2][l]);
        if (want_kv) kv[i] += Eigen::Vector3d(kvo[3 * a][l], kvo[3 * a + 1][l], kvo[3 * a + 2][l]);
        Eigen::Matrix3d& m = diag[i];
        m(0, 0) += dg[6 * a][l];
        m(0, 1) += dg[6 * a + 1][l];
        m(0, 2) += dg[6 * a + 2][l];
        m(1, 1) += dg[6 * a + 3][l];
        m(1, 2) += dg[6 * a + 4][l];
        m(2, 2) += dg[6 * a + 5][l];
      }
    }
    // Padding lanes: zero rows on node 0.
    for (std::size_t l = lanes; l < kLanes; ++l) {
      for (auto& lane : k.c) lane[l] = 0;
      k.ratio[l] = 0;
      for (auto& lane : k.nodes) lane[l] = 0;
    }
  }
}

// Flattened like the rest of the product (linearised_system.cc): Eigen's 3-vector kernels inline.
[[gnu::flatten]] void CorotationalRows::add_product(std::span<const Eigen::Vector3d> p,
                                                    std::span<Eigen::Vector3d> y) const {
  for (const Pack& k : packs_) {
    // d_j = p_j - p_0 per lane: the gather.
    alignas(32) std::array<Lanes, 9> d;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const Eigen::Vector3d& p0 = p[static_cast<std::size_t>(k.nodes[0][l])];
      for (std::size_t j = 0; j < 3; ++j) {
        const Eigen::Vector3d dj = p[static_cast<std::size_t>(k.nodes[j + 1][l])] - p0;
        for (std::size_t axis = 0; axis < 3; ++axis) d[3 * j + axis][l] = dj[axis];
      }
    }
    // H = sum_j d_j c_j^T, sigma = H + H^T + ratio tr(H) I (symmetric), o_j = sigma c_j; each
    // line below is one instruction for the four lanes.
    alignas(32) std::array<Lanes, 12> o;  // o[3 a + axis][lane], a = node 0..3
    const auto& c = k.c;
#pragma GCC ivdep
    for (std::size_t l = 0; l < kLanes; ++l) {
      double h[3][3];
      for (std::size_t r = 0; r < 3; ++r) {
        for (std::size_t s = 0; s < 3; ++s) {
          h[r][s] = d[r][l] * c[s][l] + d[3 + r][l] * c[3 + s][l] + d[6 + r][l] * c[6 + s][l];
        }
      }
      const double vol = k.ratio[l] * (h[0][0] + h[1][1] + h[2][2]);
      const double s00 = 2 * h[0][0] + vol, s11 = 2 * h[1][1] + vol, s22 = 2 * h[2][2] + vol;
      const double s01 = h[0][1] + h[1][0], s02 = h[0][2] + h[2][0], s12 = h[1][2] + h[2][1];
      for (std::size_t j = 0; j < 3; ++j) {
        const double c0 = c[3 * j][l], c1 = c[3 * j + 1][l], c2 = c[3 * j + 2][l];
        o[3 * (j + 1)][l] = s00 * c0 + s01 * c1 + s02 * c2;
        o[3 * (j + 1) + 1][l] = s01 * c0 + s11 * c1 + s12 * c2;
        o[3 * (j + 1) + 2][l] = s02 * c0 + s12 * c1 + s22 * c2;
      }
      for (std::size_t axis = 0; axis < 3; ++axis) {
        o[axis][l] = -(o[3 + axis][l] + o[6 + axis][l] + o[9 + axis][l]);
      }
    }
    // The scatter, in element order (shared nodes accumulate as in the scalar loop).
    for (std::size_t l = 0; l < kLanes; ++l) {
      for (std::size_t a = 0; a < 4; ++a) {
        y[static_cast<std::size_t>(k.nodes[a][l])] +=
            Eigen::Vector3d(o[3 * a][l], o[3 * a + 1][l], o[3 * a + 2][l]);
      }
    }
  }
}

}  // namespace hvss::tissue
