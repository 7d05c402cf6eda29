# hvss_session_values: the plain values client and server exchange (values.h), below the
# transport that converts them and the programs on both sides.
add_library(hvss_session_values INTERFACE)
target_include_directories(hvss_session_values INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_session_values INTERFACE Eigen3::Eigen)
