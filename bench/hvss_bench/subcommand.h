#pragma once
// How an hvss-bench experiment registers itself with main.cc in two lines: it adds its subcommand
// and options to the parent and hands back what to run when that subcommand was chosen.

#include <functional>

namespace CLI {
class App;
}

namespace hvss::bench {

struct Subcommand {
  CLI::App* app = nullptr;
  std::function<void()> run;
};

}  // namespace hvss::bench
