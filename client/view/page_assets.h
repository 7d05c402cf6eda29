#pragma once
// The files hvss-view serves, read once at start-up into memory: the page (client/view/page:
// index.html, app.js, style.css) and Debian's three.js (libjs-three: three.min.js and the
// examples' OrbitControls.js). Only these paths exist; nothing is read from disk per request, so
// no request can name another file.

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace hvss::view {

struct Asset {
  std::string path;          // URL path, e.g. "/app.js"
  std::string content_type;  // e.g. "text/javascript; charset=utf-8"
  std::shared_ptr<const std::string> body;
};

class PageAssets {
 public:
  // Throws std::runtime_error naming a missing or unreadable file (and, for three.js, the package
  // that provides it).
  static PageAssets load(const std::filesystem::path& page_dir,
                         const std::filesystem::path& three_dir);

  // "/" is index.html; nullptr for any other path than the served files.
  const Asset* find(std::string_view path) const;
  const std::vector<Asset>& all() const { return assets_; }

 private:
  std::vector<Asset> assets_;
};

}  // namespace hvss::view
