// load_scene_topology / topology_mismatch (client/observe/scene_topology.h) on the paper's scene.

#include "client/observe/scene_topology.h"

#include <gtest/gtest.h>

namespace hvss::observe {
namespace {

const std::string kScene = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";

TEST(SceneTopology, HasEveryDeformableObjectWithCellsAndRestShapeInMetres) {
  const auto t = load_scene_topology(kScene);
  EXPECT_EQ(t.scene_name, "kidney_tumor");
  ASSERT_EQ(t.objects.size(), 2u);
  for (const auto& o : t.objects) {
    EXPECT_GT(o.tets.size(), 100u) << o.name;
    EXPECT_GT(o.surface.size(), 100u) << o.name;
    ASSERT_EQ(o.rest_positions.size() % 3, 0u);
    for (double x : o.rest_positions) EXPECT_LT(std::abs(x), 0.2) << o.name;  // m, not mm
  }
  EXPECT_NE(t.find("kidney"), nullptr);
  EXPECT_EQ(t.find("liver"), nullptr);
}

TEST(SceneTopology, MismatchNamesObjectAndCounts) {
  const auto t = load_scene_topology(kScene);
  client::ReceivedMesh m;
  m.object = "kidney";
  m.positions = t.find("kidney")->rest_positions;
  m.vertex_count = static_cast<uint32_t>(m.positions.size() / 3);
  EXPECT_FALSE(topology_mismatch(t, m));
  m.positions.resize(m.positions.size() - 3);
  m.vertex_count -= 1;
  const auto why = topology_mismatch(t, m);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("kidney"), std::string::npos) << *why;
  m.object = "liver";
  ASSERT_TRUE(topology_mismatch(t, m));
  EXPECT_NE(topology_mismatch(t, m)->find("liver"), std::string::npos);
}

}  // namespace
}  // namespace hvss::observe
