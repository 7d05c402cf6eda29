#include "server/tissue/material_calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hvss::tissue {

LameParameters lame_parameters(const Material& m) {
  if (!(m.youngs_modulus > 0) || !(m.poisson_ratio >= 0 && m.poisson_ratio < 0.5)) {
    throw std::invalid_argument("tissue material: need E > 0 and 0 <= nu < 0.5");
  }
  const double e = m.youngs_modulus;
  const double nu = m.poisson_ratio;
  return {e / (2 * (1 + nu)), e * nu / ((1 + nu) * (1 - 2 * nu))};
}

double distance_stiffness(const Material& m, double incident_volume) {
  return m.distance_scale * kDistancePerShearModulus * lame_parameters(m).mu * incident_volume;
}

double volume_stiffness(const Material& m, double rest_volume) {
  const LameParameters l = lame_parameters(m);
  return m.volume_scale * std::max(l.lambda - l.mu, 0.0) * std::abs(rest_volume);
}

double area_stiffness(const Material& m, double rest_area) {
  return m.area_scale * kAreaMembraneShare * lame_parameters(m).mu * rest_area *
         std::sqrt(rest_area);
}

}  // namespace hvss::tissue
