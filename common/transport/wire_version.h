#pragma once
// Wire format version carried as field 1 (`version`) of every top-level message of
// proto/hvss/v1/wire.proto. Readers drop anything else (DropReason::kWrongVersion).

#include <cstdint>

namespace hvss::transport {

inline constexpr uint32_t kWireVersion = 1;

}  // namespace hvss::transport
