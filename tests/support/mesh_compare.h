#pragma once
// Checks a client's rebuilt meshes (hvss-client --mesh-out) against the server's exact final
// meshes (hvss-server --final-mesh): the same objects at the same step, in sync, every coordinate
// within the codec's bound max(scale / 2, threshold) (common/transport/mesh_codec.h) plus JSON's
// decimal round trip of doubles (exact to ~1e-17 m here). Used by the loop and the fault tests.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hvss::testing {

inline void expect_meshes_match(const nlohmann::json& server_mesh,
                                const nlohmann::json& client_mesh) {
  EXPECT_TRUE(client_mesh["at_final_step"].get<bool>()) << client_mesh.dump().substr(0, 400);
  EXPECT_EQ(client_mesh["server_step"], server_mesh["step"]);
  const double bound = server_mesh["error_bound_m"].get<double>();
  EXPECT_GT(bound, 0);
  const auto& so = server_mesh["objects"];
  const auto& co = client_mesh["objects"];
  ASSERT_EQ(so.size(), co.size());
  ASSERT_GE(so.size(), 2u);  // kidney and tumour
  for (std::size_t i = 0; i < so.size(); ++i) {
    ASSERT_EQ(so[i]["name"], co[i]["name"]);
    EXPECT_EQ(so[i]["step"], co[i]["step"]) << so[i]["name"];
    EXPECT_TRUE(co[i]["in_sync"].get<bool>()) << so[i]["name"];
    const auto sp = so[i]["positions"].get<std::vector<double>>();
    const auto cp = co[i]["positions"].get<std::vector<double>>();
    ASSERT_EQ(sp.size(), cp.size());
    double worst = 0;
    for (std::size_t k = 0; k < sp.size(); ++k) worst = std::max(worst, std::abs(sp[k] - cp[k]));
    EXPECT_LE(worst, bound + 1e-12) << so[i]["name"];
  }
}

}  // namespace hvss::testing
