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

Eigen::Vector3d evaluate(const LocalContactModel& model, const Eigen::Vector3d& x) noexcept {
  return AffineForceField::from(model).evaluate(x);
}

ContactModelBlender::ContactModelBlender(int fade_ticks) : fade_ticks_(fade_ticks) {
  if (fade_ticks < 1) throw std::invalid_argument("ContactModelBlender: fade_ticks must be >= 1");
  // Ages of the models after the base are distinct (one per tick) and below fade_ticks.
  fields_.reserve(static_cast<std::size_t>(fade_ticks) + 1);
  fields_.push_back({AffineForceField{}, fade_ticks_});  // no contact, settled
}

void ContactModelBlender::set_target(const LocalContactModel& model) noexcept {
  set_target(AffineForceField::from(model));
}

void ContactModelBlender::set_target(const AffineForceField& field) noexcept {
  // A second model in the same tick: the first one's weight r(0) - r(0) is zero for ever, so
  // replacing it changes nothing now and keeps the capacity bound.
  if (fields_.size() > 1 && fields_.back().age == 0) {
    fields_.back().field = field;
    return;
  }
  fields_.push_back({field, 0});  // weight r(0) = 0: the force does not change this tick
}

void ContactModelBlender::tick() noexcept {
  for (Entry& e : fields_) e.age = std::min(e.age + 1, fade_ticks_);
  // Everything before the newest fully faded-in model has weight zero: it becomes the base.
  for (std::size_t i = fields_.size(); i-- > 1;) {
    if (fields_[i].age >= fade_ticks_) {
      fields_.erase(fields_.begin(), fields_.begin() + static_cast<std::ptrdiff_t>(i));
      break;
    }
  }
}

Eigen::Vector3d ContactModelBlender::evaluate(const Eigen::Vector3d& x) const noexcept {
  // w_i = r(age_i) - r(age_(i+1)) with r = 1 for the base and r = 0 after the newest: the
  // weights telescope to one. Zero-weight entries are skipped (a released model costs nothing).
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < fields_.size(); ++i) {
    const double upper = i == 0 ? 1.0 : ramp(fields_[i].age);
    const double lower = i + 1 < fields_.size() ? ramp(fields_[i + 1].age) : 0.0;
    const double w = upper - lower;
    if (w > 0) f += w * fields_[i].field.evaluate(x);
  }
  return f;
}

double ContactModelBlender::weight() const noexcept {
  return fields_.size() == 1 ? 1.0 : ramp(fields_.back().age);
}

void ContactModelBlender::reset() noexcept {
  fields_.clear();
  fields_.push_back({AffineForceField{}, fade_ticks_});
}

}  // namespace hvss::render
