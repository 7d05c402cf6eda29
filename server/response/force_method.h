#pragma once
// The force-feedback step (paper, Sec. II-C): the response force on the tool for this step,
// computed after the deformation step has run.

#include "server/deformation/contact_frame.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <string_view>

namespace hvss::response {

class ForceMethod {
 public:
  virtual ~ForceMethod() = default;
  virtual std::string_view name() const = 0;
  virtual Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                                     const tissue::MassPointModel& model) = 0;
};

}  // namespace hvss::response
