#include "common/transport/codec.h"

#include <cmath>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

namespace hvss::transport {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

void append_varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

template <class T>
bool repeated_finite(const Reflection& r, const Message& m, const FieldDescriptor* f) {
  for (T v : r.GetRepeatedFieldRef<T>(m, f)) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

bool encode_payload_unstamped(const google::protobuf::Message& msg, std::string& out) {
  out.clear();
  return msg.AppendToString(&out);
}

bool encode_payload(const google::protobuf::Message& msg, std::string& out) {
  if (!encode_payload_unstamped(msg, out)) return false;
  // Field 1, wire type 0 (varint): tag byte (1 << 3) | 0.
  out.push_back(static_cast<char>(0x08));
  append_varint(out, kWireVersion);
  return true;
}

bool all_finite(const Message& msg) {
  const Reflection& r = *msg.GetReflection();
  // ListFields gives only the fields that are set, so small messages cost a few field visits.
  std::vector<const FieldDescriptor*> fields;
  r.ListFields(msg, &fields);
  for (const FieldDescriptor* f : fields) {
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        if (f->is_repeated() ? !repeated_finite<double>(r, msg, f)
                             : !std::isfinite(r.GetDouble(msg, f))) {
          return false;
        }
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        if (f->is_repeated() ? !repeated_finite<float>(r, msg, f)
                             : !std::isfinite(r.GetFloat(msg, f))) {
          return false;
        }
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        if (f->is_repeated()) {
          for (int i = 0, n = r.FieldSize(msg, f); i < n; ++i) {
            if (!all_finite(r.GetRepeatedMessage(msg, f, i))) return false;
          }
        } else if (!all_finite(r.GetMessage(msg, f))) {
          return false;
        }
        break;
      default:
        break;
    }
  }
  return true;
}

std::optional<DropReason> check_structure(const hvss::v1::ToolCommand& m, const EnvelopeHeader& h) {
  if (m.seat() != h.seat) return DropReason::kInvalid;
  return std::nullopt;
}

std::optional<DropReason> check_structure(const hvss::v1::Feedback& m, const EnvelopeHeader& h) {
  if (m.seat() != h.seat) return DropReason::kInvalid;
  const int k = m.model().stiffness_size();
  if (k != 0 && k != 9) return DropReason::kInvalid;
  if (m.model().valid() && k != 9) return DropReason::kInvalid;
  return std::nullopt;
}

std::optional<DropReason> check_structure(const hvss::v1::MeshKeyframe& m,
                                          const EnvelopeHeader& h) {
  if (m.object_id() != h.seat) return DropReason::kInvalid;
  if (static_cast<uint64_t>(m.positions_size()) != 3ull * m.vertex_count()) {
    return DropReason::kInvalid;
  }
  return std::nullopt;
}

std::optional<DropReason> check_structure(const hvss::v1::MeshDelta& m, const EnvelopeHeader& h) {
  if (m.object_id() != h.seat) return DropReason::kInvalid;
  if (m.displacements_size() != 3 * m.indices_size()) return DropReason::kInvalid;
  if (!(m.scale_m() > 0)) return DropReason::kInvalid;
  if (m.step() <= m.base_step()) return DropReason::kInvalid;
  for (int i = 1; i < m.indices_size(); ++i) {
    if (m.indices(i) <= m.indices(i - 1)) return DropReason::kInvalid;
  }
  return std::nullopt;
}

std::optional<DropReason> check_structure(const hvss::v1::SessionStatus&, const EnvelopeHeader&) {
  return std::nullopt;
}

const char* to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kMalformed:
      return "malformed";
    case DropReason::kOversized:
      return "oversized";
    case DropReason::kWrongVersion:
      return "wrong_version";
    case DropReason::kWrongKind:
      return "wrong_kind";
    case DropReason::kNonFinite:
      return "non_finite";
    case DropReason::kInvalid:
      return "invalid";
  }
  return "?";
}

}  // namespace hvss::transport
