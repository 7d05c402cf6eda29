# hvss-view (docs/VIEW.md): a live view of a session in the browser. The DDS side reuses the
# observer's mesh receiver and scene topology; HTTP + WebSocket is libwebsockets (Debian's
# libwebsockets-dev, a C library: nothing header-heavy to compile); the page is client/view/page
# with Debian's three.js (libjs-three), both read at start-up.
# Optional: a build without libwebsockets (the server's container image) leaves hvss-view and its
# tests out.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LWS IMPORTED_TARGET libwebsockets>=4.1)
if(NOT LWS_FOUND)
  message(STATUS "hvss-view: libwebsockets >= 4.1 not found (deploy/setup.sh installs "
                 "libwebsockets-dev): not built")
  return()
endif()

add_library(hvss_view STATIC
  page_assets.cc
  session_feed.cc
  session_model.cc
  view_options.cc
  web_server.cc)
target_include_directories(hvss_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_view PUBLIC hvss_observe hvss_transport PkgConfig::LWS spdlog::spdlog
                      nlohmann_json::nlohmann_json)

add_executable(hvss-view view_main.cc)
target_link_libraries(hvss-view PRIVATE hvss_view hvss_cli hvss_scene_file)
target_compile_definitions(hvss-view PRIVATE
  HVSS_VIEW_PAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/page")
