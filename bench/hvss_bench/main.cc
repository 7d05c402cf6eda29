// hvss-bench: the project's experiments, one subcommand each.
//   table3   the paper's Table III (force variance per method, map, smooth; penetration)

#include "bench/hvss_bench/table3.h"
#include "common/cli/command_line.h"
#include "server/scene/method_names.h"
#include "server/scene/scene_loader.h"

#include <spdlog/spdlog.h>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"hvss-bench: experiments on the hybrid collision response", "hvss-bench"};
  app.require_subcommand(1);
  std::string log_level = "info";
  hvss::cli::add_log_level(app, log_level);

  std::string scene_file = std::string(HVSS_SOURCE_DIR) + "/scenes/kidney_tumor.pbtxt";
  std::string deformation = "contact_surface";
  bool json = false;
  hvss::bench::Table3Options t3;
  auto* table3 = app.add_subcommand("table3", "The paper's Table III on the press_tumour path");
  table3->add_option("--scene", scene_file, "Scene file")->capture_default_str();
  table3->add_option("--deformation", deformation, "Deformation method of the force runs")
      ->check(CLI::IsMember(hvss::scene::deformation_methods()))
      ->capture_default_str();
  table3->add_option("--smooth-steps", t3.smooth_steps, "Algorithm II stepAmount (haptic ticks)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  table3->add_option("--force-threshold", t3.force_threshold, "Map step forceThreshold (N)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  table3->add_flag("--json", json, "Print one JSON object instead of the table");
  table3->fallthrough();  // --log-level after the subcommand

  if (auto code = hvss::cli::parse(app, argc, argv, log_level)) return *code;
  try {
    if (*table3) {
      const auto scene = hvss::scene::load_scene(scene_file);
      t3.deformation = hvss::scene::deformation_methods().at(deformation);
      const auto result = hvss::bench::table3(scene, t3);
      std::cout << (json ? result.dump() + "\n" : hvss::bench::format_table3(result));
    }
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
