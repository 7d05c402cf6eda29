// libFuzzer target: a scene file from bytes, through parse_scene() (server/scene/scene_loader.h):
// the protobuf text parser, then the validator that fills defaults and checks every value. Mesh
// paths resolve against the repository's scenes/ folder, so the seeds' meshes/kidney.msh etc.
// exist and the fuzzer gets past the file checks into the rest of the validation. The documented
// failure is SceneError; any other exception escapes and is a finding.
//
// A scene that validates must also be usable the way the programs use it:
//  * printing it and parsing the text again gives the same scene (the validated scene has
//    absolute mesh paths and no unset choices, so validation is idempotent on it);
//  * the integers the programs derive from timing are representable: the tissue sub-step count
//    (server/loop/simulation.cc: lround(server period / tissue_dt_s), kept in an int) and the
//    networked server's period in whole nanoseconds (a divisor in its fixed-rate schedule).

#include "common/scene/scene_error.h"
#include "common/scene/scene_loader.h"
#include "tests/fuzz/fuzz_check.h"

#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>

#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#ifndef HVSS_SOURCE_DIR
#error "HVSS_SOURCE_DIR must name the source tree (scene mesh paths resolve against scenes/)"
#endif

namespace {

// libprotobuf logs every string field with invalid UTF-8 at ERROR level; at thousands of inputs
// a second that drowns the fuzzer's own output. Drops are what matters, and they are checked.
[[maybe_unused]] const bool kQuietProtobuf = [] {
  google::protobuf::SetLogHandler(nullptr);
  return true;
}();

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const char* base = HVSS_SOURCE_DIR "/scenes";
  hvss::v1::Scene scene;
  try {
    scene = hvss::scene::parse_scene(text, "fuzz.pbtxt", base);
  } catch (const hvss::scene::SceneError&) {
    return 0;
  }

  const double rate = scene.timing().server_rate_hz();
  const double substeps = (1.0 / rate) / scene.timing().tissue_dt_s();
  HVSS_FUZZ_CHECK(std::isfinite(substeps) && std::round(substeps) >= 1 &&
                  std::round(substeps) <= INT_MAX);
  // server/network/networked_server.cc: llround(1e9 / rate) is the schedule's period, a divisor.
  HVSS_FUZZ_CHECK(std::isfinite(1e9 / rate) && std::llround(1e9 / rate) >= 1);

  std::string printed;
  HVSS_FUZZ_CHECK(google::protobuf::TextFormat::PrintToString(scene, &printed));
  hvss::v1::Scene again;
  try {
    again = hvss::scene::parse_scene(printed, "fuzz-reprinted.pbtxt", base);
  } catch (const hvss::scene::SceneError&) {
    HVSS_FUZZ_CHECK(!"a validated scene must validate again once printed");
  }
  HVSS_FUZZ_CHECK(google::protobuf::util::MessageDifferencer::Equals(scene, again));
  return 0;
}
