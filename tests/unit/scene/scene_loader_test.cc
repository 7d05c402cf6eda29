// The scene loader accepts a well-formed scene, fills defaults, and rejects every malformation
// with the field's path (or line:column) and the reason.

#include "common/scene/scene_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace {

using hvss::scene::parse_scene;
using hvss::scene::SceneError;
using testing::HasSubstr;

class SceneLoaderTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("hvss_scene_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "a.msh") << "placeholder: only existence is checked here\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string valid() const {
    return R"scene(
      name: "t"
      objects {
        name: "kidney"
        mesh: "a.msh"
        material { density_kg_m3: 1050 youngs_modulus_pa: 1e4 poisson_ratio: 0.45 damping_s: 0.01 }
        fixed_regions { min { x: 0 y: 0 z: 0 } max { x: 1 y: 1 z: 1 } }
      }
      objects {
        name: "tumour"
        mesh: "a.msh"
        material { density_kg_m3: 1050 youngs_modulus_pa: 3e4 poisson_ratio: 0.45 }
        bound_to: "kidney"
        bind_distance: 0.001
        bind_stiffness_n_per_m: 200
      }
      tool { name: "tool" mesh: "a.msh" radius: 0.005 start { z: 0.05 } }
      methods { deformation: DEFORMATION_PENALTY force: FORCE_PENALTY penalty_stiffness_n_per_m: 300 }
      timing { server_rate_hz: 500 tissue_dt_s: 0.001 }
    )scene";
  }

  // Replaces the first occurrence of `from` in the valid scene and expects an error containing
  // `what`.
  void expect_error(const std::string& from, const std::string& to, const std::string& what) {
    std::string text = valid();
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    try {
      parse_scene(text, "x.pbtxt", dir_);
      FAIL() << "accepted: " << to;
    } catch (const SceneError& e) {
      EXPECT_THAT(e.what(), HasSubstr("x.pbtxt")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
    }
  }

  std::filesystem::path dir_;
};

TEST_F(SceneLoaderTest, AcceptsValidSceneAndFillsDefaults) {
  const auto s = parse_scene(valid(), "x.pbtxt", dir_);
  ASSERT_EQ(s.objects_size(), 2);
  EXPECT_EQ(s.objects(0).mesh_scale(), 1.0);
  EXPECT_EQ(s.objects(0).material().distance_scale(), 1.0);
  EXPECT_EQ(s.backtracking().step_amount(), 10);
  EXPECT_DOUBLE_EQ(s.backtracking().epsilon(), 1e-4);
  EXPECT_EQ(s.integrator(), hvss::v1::IMPLICIT_EULER);
  EXPECT_TRUE(std::filesystem::path(s.objects(0).mesh()).is_absolute());
}

TEST_F(SceneLoaderTest, TissueModelIsChosenPerObjectAndDefaultsToMassPoint) {
  std::string text = valid();
  text.insert(text.find("bound_to: \"kidney\""), "model: COROTATIONAL_FEM\n        ");
  const auto s = parse_scene(text, "x.pbtxt", dir_);
  EXPECT_EQ(s.objects(0).model(), hvss::v1::MASS_POINT);
  EXPECT_EQ(s.objects(1).model(), hvss::v1::COROTATIONAL_FEM);
  // The Teschner scales mean nothing to the FEM tier: named as an error, not ignored.
  expect_error("poisson_ratio: 0.45 }\n        bound_to",
               "poisson_ratio: 0.45 area_scale: 2 }\n        model: COROTATIONAL_FEM bound_to",
               "objects[1].material.area_scale: applies to MASS_POINT objects only");
  expect_error("bound_to: \"kidney\"", "model: FEM bound_to: \"kidney\"", "FEM");
}

TEST_F(SceneLoaderTest, DefaultMethodsAreThePapers) {
  std::string text = valid();
  const std::string methods = "deformation: DEFORMATION_PENALTY force: FORCE_PENALTY ";
  text.erase(text.find(methods), methods.size());
  const auto s = parse_scene(text, "x.pbtxt", dir_);
  EXPECT_EQ(s.methods().deformation(), hvss::v1::DEFORMATION_CONTACT_SURFACE);
  EXPECT_EQ(s.methods().force(), hvss::v1::FORCE_INSERT_SPRING);
}

TEST_F(SceneLoaderTest, UnknownFieldNamesLineAndField) {
  expect_error("name: \"t\"", "name: \"t\"\n colour: 3", "colour");
  expect_error("name: \"t\"", "name: \"t\"\n colour: 3", "3:");  // line 3 of the text
}

TEST_F(SceneLoaderTest, SyntaxErrorNamesPosition) {
  expect_error("radius: 0.005", "radius: 0.005 }", ":");
}

TEST_F(SceneLoaderTest, WrongTypeIsRejected) {
  expect_error("radius: 0.005", "radius: \"big\"", "Expected double");
  expect_error("radius: 0.005", "radius: \"big\"", "radius: \"big\"");  // quotes the line
}

TEST_F(SceneLoaderTest, MissingMeshFile) {
  expect_error("mesh: \"a.msh\"", "mesh: \"nope.msh\"", "objects[0].mesh: mesh file");
}

TEST_F(SceneLoaderTest, OutOfRangeValues) {
  expect_error("density_kg_m3: 1050", "density_kg_m3: 0",
               "objects[0].material.density_kg_m3: must be > 0");
  expect_error("youngs_modulus_pa: 1e4", "youngs_modulus_pa: -5",
               "objects[0].material.youngs_modulus_pa");
  expect_error("poisson_ratio: 0.45", "poisson_ratio: 0.5", "poisson_ratio: must be in [0, 0.5)");
  expect_error("tissue_dt_s: 0.001", "tissue_dt_s: 0", "timing.tissue_dt_s: must be > 0");
  expect_error("tissue_dt_s: 0.001", "tissue_dt_s: -0.001", "timing.tissue_dt_s");
  expect_error("tissue_dt_s: 0.001", "tissue_dt_s: 0.0007", "whole multiple");
  expect_error("server_rate_hz: 500", "server_rate_hz: 100",
               "timing.server_rate_hz: must be >= 250");
  expect_error("radius: 0.005", "radius: 0", "tool.radius: must be > 0");
  expect_error("penalty_stiffness_n_per_m: 300", "penalty_stiffness_n_per_m: -1",
               "methods.penalty_stiffness_n_per_m");
  expect_error("bind_stiffness_n_per_m: 200", "bind_stiffness_n_per_m: 0",
               "objects[1].bind_stiffness_n_per_m");
  expect_error("radius: 0.005", "radius: inf", "tool.radius: must be a finite number");
  expect_error("radius: 0.005", "radius: nan", "tool.radius: must be a finite number");
  expect_error("timing {", "solver { cg_tolerance: 1 }\n      timing {",
               "solver.cg_tolerance: must be in (0, 1)");
  expect_error("timing {", "solver { cg_tolerance: -0.1 }\n      timing {", "solver.cg_tolerance");
  expect_error("timing {", "solver { coarse_nodes_per_aggregate: 3 }\n      timing {",
               "solver.coarse_nodes_per_aggregate: must be >= 4");
  expect_error("timing {", "solver { coarse_refresh_steps: 0 }\n      timing {",
               "solver.coarse_refresh_steps: must be >= 1");
  expect_error("timing {", "solver { sleep_force_n: 0 }\n      timing {",
               "solver.sleep_force_n: must be > 0");
  expect_error("timing {", "solver { sleep_velocity_m_s: -1 }\n      timing {",
               "solver.sleep_velocity_m_s: must be > 0");
  expect_error("timing {", "solver { sleep_steps: 0 }\n      timing {",
               "solver.sleep_steps: must be >= 1");
  expect_error("timing {", "solver { step_budget_fraction: 1 }\n      timing {",
               "solver.step_budget_fraction: must be in [0, 1)");
  expect_error("timing {", "solver { step_budget_fraction: -0.5 }\n      timing {",
               "solver.step_budget_fraction: must be in [0, 1)");
}

// The valid scene runs at 500 Hz with 1 ms sub-steps: two per 2 ms period.
TEST_F(SceneLoaderTest, StepBudgetSharesThePeriodBetweenSubSteps) {
  const auto unset = parse_scene(valid(), "x.pbtxt", dir_);
  EXPECT_EQ(hvss::scene::step_budget_s(unset, false), 0);  // offline: deterministic, no deadline
  EXPECT_NEAR(hvss::scene::step_budget_s(unset, true),
              hvss::scene::kRealTimeBudgetFraction * 2e-3 / 2, 1e-15);
  std::string text = valid();
  text.replace(text.find("timing {"), 8, "solver { step_budget_fraction: 0.5 }\n      timing {");
  const auto set = parse_scene(text, "x.pbtxt", dir_);
  EXPECT_NEAR(hvss::scene::step_budget_s(set, false), 0.5e-3, 1e-15);
  EXPECT_NEAR(hvss::scene::step_budget_s(set, true), 0.5e-3, 1e-15);
}

TEST_F(SceneLoaderTest, InconsistentReferences) {
  expect_error("bound_to: \"kidney\"", "bound_to: \"liver\"",
               "objects[1].bound_to: no object named 'liver'");
  expect_error("bound_to: \"kidney\"", "bound_to: \"tumour\"", "bound to itself");
  expect_error("name: \"tumour\"", "name: \"kidney\"", "objects[1].name: duplicate");
  expect_error("max { x: 1 y: 1 z: 1 }", "max { x: -1 y: 1 z: 1 }",
               "fixed_regions[0]: min must not exceed max");
  expect_error("start { z: 0.05 }", "start { z: 0.05 } touches: \"kidney\" touches: \"liver\"",
               "tool.touches[1]: no object named 'liver' (objects: kidney, tumour)");
  expect_error("start { z: 0.05 }", "start { z: 0.05 } touches: \"tumour\" touches: \"tumour\"",
               "tool.touches[1]: 'tumour' is named twice");
}

TEST_F(SceneLoaderTest, MissingPartsAreNamed) {
  expect_error("tool { name: \"tool\" mesh: \"a.msh\" radius: 0.005 start { z: 0.05 } }", "",
               "tool: a scene needs a tool");
}

TEST(SceneLoaderFile, MissingSceneFile) {
  EXPECT_THROW(hvss::scene::load_scene("/nonexistent/scene.pbtxt"), SceneError);
}

}  // namespace
