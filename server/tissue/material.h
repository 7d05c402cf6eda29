#pragma once
// Material of one deformable body, in SI units. Mirrors hvss.v1.MassPointMaterial without
// depending on protobuf: the scene loader copies the fields over.

namespace hvss::tissue {

struct Material {
  double density;         // [kg/m^3]
  double youngs_modulus;  // E [Pa]
  double poisson_ratio;   // nu [-], 0 <= nu < 0.5
  // Rayleigh-like damping: each constraint gets k_d = damping_s * k [J s] (scene.proto).
  double damping_s;
  // Multipliers of the calibrated stiffness of each constraint family (see
  // material_calibration.h); 1 reproduces the calibration.
  double distance_scale = 1, area_scale = 1, volume_scale = 1;
};

}  // namespace hvss::tissue
