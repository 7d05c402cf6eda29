#include "client/view/page_assets.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace hvss::view {
namespace {

std::shared_ptr<const std::string> read_file(const std::filesystem::path& file,
                                             const std::string& hint) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("hvss-view: cannot read " + file.string() + hint);
  std::ostringstream ss;
  ss << in.rdbuf();
  return std::make_shared<const std::string>(ss.str());
}

}  // namespace

PageAssets PageAssets::load(const std::filesystem::path& page_dir,
                            const std::filesystem::path& three_dir) {
  const std::string page_hint = " (the page's folder: --page-dir)";
  const std::string three_hint =
      " (three.js: install Debian's libjs-three, deploy/setup.sh, or pass --three-dir)";
  const std::string js = "text/javascript; charset=utf-8";
  PageAssets out;
  out.assets_ = {
      {"/index.html", "text/html; charset=utf-8", read_file(page_dir / "index.html", page_hint)},
      {"/app.js", js, read_file(page_dir / "app.js", page_hint)},
      {"/style.css", "text/css; charset=utf-8", read_file(page_dir / "style.css", page_hint)},
      {"/three.min.js", js, read_file(three_dir / "three.min.js", three_hint)},
      {"/OrbitControls.js", js,
       read_file(three_dir / "examples" / "js" / "controls" / "OrbitControls.js", three_hint)},
  };
  return out;
}

const Asset* PageAssets::find(std::string_view path) const {
  if (path == "/") path = "/index.html";
  for (const auto& a : assets_) {
    if (a.path == path) return &a;
  }
  return nullptr;
}

}  // namespace hvss::view
