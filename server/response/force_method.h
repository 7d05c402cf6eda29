#pragma once
// The force-feedback step (paper, Sec. II-C): the response force on the tool for this step,
// computed after the deformation step has run.

#include "server/deformation/contact_frame.h"
#include "server/tissue/mass_point_model.h"

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace hvss::response {

class ForceMethod {
 public:
  virtual ~ForceMethod() = default;
  virtual std::string_view name() const = 0;
  virtual Eigen::Vector3d tool_force(const deformation::ContactFrame& frame,
                                     const tissue::MassPointModel& model) = 0;
  // The local stiffness S = -dF/dx of the tool force with respect to the tool centre, at the
  // state of the last tool_force() call with the tissue held fixed (N/m, symmetric PSD): what
  // the client's local contact model renders between two server steps (its
  // f(x) = f_ref - S (x - x_ref), client/render/local_contact_model.h). nullopt when the method
  // has no such tangent, and the server falls back to its estimate
  // (network::ContactStiffnessEstimator).
  virtual std::optional<Eigen::Matrix3d> tool_stiffness() const { return std::nullopt; }
};

}  // namespace hvss::response
