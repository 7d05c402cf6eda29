#pragma once
// The weights of the linearised system A = mass M + damping D + stiffness K
// (linearised_system.h).

namespace hvss::tissue {

// e.g. {1, h, h^2} for the backward Euler step (Baraff & Witkin 1998, Eq. 6), {0, 0, 1} for K.
struct SystemCoefficients {
  double mass;
  double damping;
  double stiffness;
};

}  // namespace hvss::tissue
