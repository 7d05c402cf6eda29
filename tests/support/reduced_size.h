#pragma once
// Heavy numeric tests run a smaller instance of the same check under the sanitizers, where the
// same computation is 10-30x slower: the paper's kidney at its quarter resolution, fewer depths
// of a sweep. The assertions stay the same; the full size runs in the Release stage
// (docs/RELIABILITY.md, "CI run time"). HVSS_TEST_REDUCED=1 selects the reduced size in any build,
// so the reduced instance can be checked where it is quick to run.

#include "hvss/v1/scene.pb.h"

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace hvss::test {

inline constexpr bool kSanitizerBuild =
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
    true;
#else
    false;
#endif
#else
    false;
#endif

// Whether this run uses the reduced size: a sanitizer build, or HVSS_TEST_REDUCED=1.
inline bool reduced_size() {
  const char* forced = std::getenv("HVSS_TEST_REDUCED");
  return kSanitizerBuild || (forced != nullptr && std::string_view(forced) == "1");
}

// The scene with every object mesh at the given resolution (NAME.msh -> NAME_0.25x.msh beside
// it, as scenes/meshes ships them), when reduced_size(); the scene unchanged otherwise.
inline v1::Scene at_test_size(v1::Scene scene, std::string_view resolution = "0.25x") {
  if (!reduced_size()) return scene;
  for (auto& o : *scene.mutable_objects()) {
    const std::filesystem::path mesh(o.mesh());
    const std::filesystem::path reduced =
        mesh.parent_path() /
        (mesh.stem().string() + "_" + std::string(resolution) + mesh.extension().string());
    if (std::filesystem::exists(reduced)) o.set_mesh(reduced.string());
  }
  return scene;
}

}  // namespace hvss::test
