# hvss-view (docs/VIEW.md): a real session watched from headless Chromium, and the
# viewer's access rules. Label view: the Release stage only (the asan and tsan presets exclude it).
if(TARGET hvss-view)
  find_package(ZLIB REQUIRED)
  hvss_add_test(NAME view_test SOURCES view_test.cc
    LIBS nlohmann_json::nlohmann_json ZLIB::ZLIB TIMEOUT 120 LABELS view)
  add_dependencies(view_test hvss-server hvss-client hvss-view)
  # The model and the access rules alone (no DDS, sockets or browser).
  hvss_add_test(NAME view_model_test SOURCES view_model_test.cc
    LIBS hvss_view nlohmann_json::nlohmann_json LABELS view)
endif()
