// The scene loader's defaults and checks for the insert-spring parameters (scene.proto Methods).

#include "common/scene/scene_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace {

using hvss::scene::parse_scene;
using hvss::scene::SceneError;
using testing::HasSubstr;

class InsertSpringSceneTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hvss_methods_insert_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "a.msh") << "placeholder: only existence is checked here\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  hvss::v1::Scene parse(const std::string& methods_extra) const {
    std::string text = R"pb(
      objects {
        name: "kidney"
        mesh: "a.msh"
        material { density_kg_m3: 1050 youngs_modulus_pa: 1e4 poisson_ratio: 0.45 }
      }
      tool { mesh: "a.msh" radius: 0.005 }
      timing { server_rate_hz: 500 tissue_dt_s: 0.002 }
    )pb";
    text += "methods { deformation: DEFORMATION_INSERT_SPRING force: FORCE_INSERT_SPRING ";
    text += "penalty_stiffness_n_per_m: 300 " + methods_extra + " }\n";
    return parse_scene(text, "test.pbtxt", dir_);
  }
  std::string error(const std::string& methods_extra) const {
    try {
      parse(methods_extra);
    } catch (const SceneError& e) {
      return e.what();
    }
    return "no error";
  }

  std::filesystem::path dir_;
};

TEST_F(InsertSpringSceneTest, Defaults) {
  const auto m = parse("").methods();
  EXPECT_DOUBLE_EQ(m.insert_spring_stiffness_n_per_m(), 20);
  EXPECT_DOUBLE_EQ(m.insert_spring_release_distance(), 0.001);
  EXPECT_EQ(m.insert_spring_max_springs(), 256);
}

TEST_F(InsertSpringSceneTest, GivenValuesKept) {
  const auto m = parse(
                     "insert_spring_stiffness_n_per_m: 35 insert_spring_release_distance: 0.002 "
                     "insert_spring_max_springs: 8")
                     .methods();
  EXPECT_DOUBLE_EQ(m.insert_spring_stiffness_n_per_m(), 35);
  EXPECT_DOUBLE_EQ(m.insert_spring_release_distance(), 0.002);
  EXPECT_EQ(m.insert_spring_max_springs(), 8);
}

TEST_F(InsertSpringSceneTest, BadValuesNamed) {
  EXPECT_THAT(error("insert_spring_stiffness_n_per_m: 0"),
              HasSubstr("methods.insert_spring_stiffness_n_per_m: must be > 0"));
  EXPECT_THAT(error("insert_spring_stiffness_n_per_m: -5"),
              HasSubstr("methods.insert_spring_stiffness_n_per_m: must be > 0"));
  EXPECT_THAT(error("insert_spring_release_distance: 0"),
              HasSubstr("methods.insert_spring_release_distance: must be > 0"));
  EXPECT_THAT(error("insert_spring_release_distance: nan"),
              HasSubstr("methods.insert_spring_release_distance: must be a finite number"));
  EXPECT_THAT(error("insert_spring_max_springs: 0"),
              HasSubstr("methods.insert_spring_max_springs: must be in [1, 4096]"));
}

}  // namespace
