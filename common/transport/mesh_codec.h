#pragma once
// Encoding of deformable-object positions into MeshKeyframe / MeshDelta (wire.proto), with the
// delta's quantization error bound kept over chains of deltas.
//
// MeshDeltaEncoder is closed-loop: it quantizes each delta against the positions the receiver will
// reconstruct (which it tracks), not against the exact previous positions. So after any chain of
// deltas each component of a vertex just sent is within scale_m / 2 of the truth, and of any vertex
// within threshold_m (unchanged vertices are not sent while their reconstruction is that close):
// errors never accumulate along the chain.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hvss/v1/wire.pb.h"

namespace hvss::transport {

// positions: x0 y0 z0 x1 ... (m). Fills every field but version (the Writer stamps it).
void make_keyframe(uint32_t object_id, const std::string& object, uint64_t step,
                   std::span<const double> positions, hvss::v1::MeshKeyframe& out);

// Reconstruction of a keyframe into doubles (the floats' rounding: ~6e-8 relative).
std::vector<double> keyframe_positions(const hvss::v1::MeshKeyframe& kf);

class MeshDeltaEncoder {
 public:
  // scale_m > 0: quantization step; threshold_m >= scale_m / 2: smallest change worth sending.
  MeshDeltaEncoder(double scale_m, double threshold_m);

  // Starts from a keyframe: the receiver's state is then exactly keyframe_positions(kf).
  void reset(const hvss::v1::MeshKeyframe& kf);

  // Delta from the receiver's state to `positions` (same vertex count as the keyframe) at `step`.
  // Returns false (out untouched) if step is not after the last one or sizes differ, or if a
  // displacement would not fit in int32 units (send a keyframe instead).
  bool encode(uint64_t step, std::span<const double> positions, hvss::v1::MeshDelta& out);

  // What the receiver holds after applying every delta returned so far.
  const std::vector<double>& receiver_state() const { return state_; }

 private:
  double scale_m_;
  double threshold_m_;
  uint32_t object_id_ = 0;
  std::string object_;
  uint64_t step_ = 0;
  std::vector<double> state_;
};

// Receiver side: applies a checked delta (codec.h) to positions held at delta.base_step().
// Returns false, leaving positions untouched, if an index is out of range or a coordinate would
// not be finite.
bool apply_delta(const hvss::v1::MeshDelta& delta, std::span<double> positions);

}  // namespace hvss::transport
