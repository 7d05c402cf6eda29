#include "common/transport/mesh_codec.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hvss::transport {

void make_keyframe(uint32_t object_id, const std::string& object, uint64_t step,
                   std::span<const double> positions, hvss::v1::MeshKeyframe& out) {
  out.Clear();
  out.set_object_id(object_id);
  out.set_object(object);
  out.set_step(step);
  out.set_vertex_count(static_cast<uint32_t>(positions.size() / 3));
  out.mutable_positions()->Reserve(static_cast<int>(positions.size()));
  for (double p : positions) out.add_positions(static_cast<float>(p));
}

std::vector<double> keyframe_positions(const hvss::v1::MeshKeyframe& kf) {
  return std::vector<double>(kf.positions().begin(), kf.positions().end());
}

MeshDeltaEncoder::MeshDeltaEncoder(double scale_m, double threshold_m)
    : scale_m_(scale_m), threshold_m_(threshold_m) {
  if (!(scale_m > 0) || !(threshold_m >= scale_m / 2)) {
    throw std::invalid_argument("MeshDeltaEncoder: need scale_m > 0 and threshold_m >= scale/2");
  }
}

void MeshDeltaEncoder::reset(const hvss::v1::MeshKeyframe& kf) {
  object_id_ = kf.object_id();
  object_ = kf.object();
  step_ = kf.step();
  state_ = keyframe_positions(kf);
}

bool MeshDeltaEncoder::encode(uint64_t step, std::span<const double> positions,
                              hvss::v1::MeshDelta& out) {
  if (step <= step_ || positions.size() != state_.size()) return false;
  constexpr double kMax = std::numeric_limits<int32_t>::max();
  hvss::v1::MeshDelta d;
  d.set_object_id(object_id_);
  d.set_object(object_);
  d.set_base_step(step_);
  d.set_step(step);
  d.set_scale_m(scale_m_);
  const std::size_t n = state_.size() / 3;
  for (std::size_t v = 0; v < n; ++v) {
    bool changed = false;
    for (int c = 0; c < 3; ++c) {
      changed |= std::abs(positions[3 * v + c] - state_[3 * v + c]) > threshold_m_;
    }
    if (!changed) continue;
    d.add_indices(static_cast<uint32_t>(v));
    for (int c = 0; c < 3; ++c) {
      const double q = std::round((positions[3 * v + c] - state_[3 * v + c]) / scale_m_);
      if (!(std::abs(q) <= kMax)) return false;
      d.add_displacements(static_cast<int32_t>(q));
    }
  }
  // Commit only once the whole delta is known to be encodable.
  for (int i = 0; i < d.indices_size(); ++i) {
    const std::size_t v = d.indices(i);
    for (int c = 0; c < 3; ++c) state_[3 * v + c] += scale_m_ * d.displacements(3 * i + c);
  }
  step_ = step;
  out = std::move(d);
  return true;
}

bool apply_delta(const hvss::v1::MeshDelta& delta, std::span<double> positions) {
  const std::size_t n = positions.size() / 3;
  if (delta.displacements_size() != 3 * delta.indices_size()) return false;
  for (uint32_t v : delta.indices()) {
    if (v >= n) return false;
  }
  // A finite but huge scale_m (or displacement) passes every message check yet overflows the
  // positions to Inf (tests/fuzz/regressions/wire/). Checked first so a refused delta changes
  // nothing (indices are distinct in a checked delta, so each sum is the final value).
  for (int i = 0; i < delta.indices_size(); ++i) {
    const std::size_t v = delta.indices(i);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(positions[3 * v + c] + delta.scale_m() * delta.displacements(3 * i + c))) {
        return false;
      }
    }
  }
  for (int i = 0; i < delta.indices_size(); ++i) {
    const std::size_t v = delta.indices(i);
    for (int c = 0; c < 3; ++c) {
      positions[3 * v + c] += delta.scale_m() * delta.displacements(3 * i + c);
    }
  }
  return true;
}

}  // namespace hvss::transport
