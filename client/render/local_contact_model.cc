#include "client/render/local_contact_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hvss::render {
namespace {

template <std::size_t N>
bool finite(const std::array<double, N>& a) {
  return std::all_of(a.begin(), a.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

Eigen::Matrix3d LocalContactModel::K() const noexcept {
  Eigen::Matrix3d k;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k(r, c) = stiffness[static_cast<std::size_t>(3 * r + c)];
  return k;
}

bool is_finite(const LocalContactModel& m) noexcept {
  return finite(m.contact_point) && finite(m.normal) && finite(m.stiffness) &&
         finite(m.reference_position) && finite(m.reference_force);
}

LocalContactModel plane_model(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                              double stiffness) noexcept {
  LocalContactModel m;
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Matrix3d K = -stiffness * n * n.transpose();
  m.valid = true;
  for (int i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    m.contact_point[u] = point[i];
    m.reference_position[u] = point[i];
    m.normal[u] = n[i];
    for (int c = 0; c < 3; ++c) m.stiffness[static_cast<std::size_t>(3 * i + c)] = K(i, c);
  }
  return m;
}

AffineForceField AffineForceField::from(const LocalContactModel& model) noexcept {
  AffineForceField f;
  if (!model.valid || !is_finite(model)) return f;
  f.K = model.K();
  f.f0 = model.f_ref() - f.K * model.x_ref();
  const Eigen::Vector3d n = model.n();
  const double len = n.norm();
  if (len > 0) f.normal = n / len;
  return f;
}

Eigen::Vector3d AffineForceField::evaluate(const Eigen::Vector3d& x) const noexcept {
  const Eigen::Vector3d f = f0 + K * x;
  if (normal.dot(f) < 0) return Eigen::Vector3d::Zero();  // released: tissue does not pull
  return f;
}

AffineForceField AffineForceField::blend(const AffineForceField& from, const AffineForceField& to,
                                         double a) noexcept {
  AffineForceField f;
  f.f0 = (1 - a) * from.f0 + a * to.f0;
  f.K = (1 - a) * from.K + a * to.K;
  const Eigen::Vector3d n = (1 - a) * from.normal + a * to.normal;
  const double len = n.norm();
  // Opposite normals cancel half-way; the newer contact's normal is the better guess then.
  f.normal = len > 1e-6 ? Eigen::Vector3d(n / len) : to.normal;
  return f;
}

Eigen::Vector3d evaluate(const LocalContactModel& model, const Eigen::Vector3d& x) noexcept {
  return AffineForceField::from(model).evaluate(x);
}

ContactModelBlender::ContactModelBlender(int fade_ticks)
    : fade_ticks_(fade_ticks), step_(fade_ticks) {
  if (fade_ticks < 1) throw std::invalid_argument("ContactModelBlender: fade_ticks must be >= 1");
}

void ContactModelBlender::set_target(const LocalContactModel& model) noexcept {
  set_target(AffineForceField::from(model));
}

void ContactModelBlender::set_target(const AffineForceField& field) noexcept {
  from_ = current_;  // the exact current blend: a restarted fade is continuous
  to_ = field;
  step_ = 0;
  weight_ = 0;
}

void ContactModelBlender::tick() noexcept {
  if (step_ >= fade_ticks_) return;
  ++step_;
  weight_ = static_cast<double>(step_) / fade_ticks_;
  // The last step lands exactly on the target (no rounding residue of the blend).
  current_ = step_ == fade_ticks_ ? to_ : AffineForceField::blend(from_, to_, weight_);
}

void ContactModelBlender::reset() noexcept {
  from_ = to_ = current_ = AffineForceField{};
  step_ = fade_ticks_;
  weight_ = 1.0;
}

}  // namespace hvss::render
