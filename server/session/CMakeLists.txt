# The session core with no transport (session.h): seats, the step, the local contact model, the
# feedback per seat; the offline run drives it along a scripted path.
add_library(hvss_session session.cc feedback_model.cc seat_table.cc offline_run.cc)
target_include_directories(hvss_session PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_session PUBLIC hvss_loop hvss_session_values hvss_trace
                      PRIVATE spdlog::spdlog)
