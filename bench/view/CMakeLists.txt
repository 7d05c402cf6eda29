# bench/view: hvss-view's floors (docs/VIEW.md). view_bench.py runs the session, the browser and
# hvss-view-load (scripted viewers that read the stream as the page does).
if(TARGET hvss-view)
  add_executable(hvss-view-load view_load.cc)
  target_include_directories(hvss-view-load PRIVATE ${PROJECT_SOURCE_DIR})  # tests/support
  target_link_libraries(hvss-view-load PRIVATE hvss_cli Threads::Threads spdlog::spdlog
                        nlohmann_json::nlohmann_json)
endif()
