# tests/unit/client: handover structures, simulated PHANToM + hand, replay device, local contact
# model, force safety, the servo tick (stable stiff wall, NaN feedback, smoothing), hvss-client.
hvss_add_test(NAME client_test
  SOURCES
    triple_buffer_test.cc
    spsc_ring_test.cc
    simulated_phantom_test.cc
    replay_device_test.cc
    make_device_test.cc
    local_contact_model_test.cc
    stiffness_limit_test.cc
    force_safety_test.cc
    servo_loop_test.cc
    client_app_test.cc
  LIBS hvss_client nlohmann_json::nlohmann_json Threads::Threads
  LABELS unit)
add_dependencies(client_test hvss-client hvss-observe)

# Separate executable: it links tests/support/counting_new.cc, which replaces the global operator new to count allocations in the tick.
hvss_add_test(NAME client_alloc_test
  SOURCES servo_alloc_test.cc ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cc
  LIBS hvss_client
  LABELS unit)

# The OpenHaptics back-end (client/device/openhaptics_device.cc) on the HD double
# (tests/support/hd_double/): compiled and run everywhere, with or without the SDK.
add_library(hvss_openhaptics_double STATIC
  ${PROJECT_SOURCE_DIR}/client/device/openhaptics_device.cc
  ${PROJECT_SOURCE_DIR}/tests/support/hd_double/hd_double.cc)
target_include_directories(hvss_openhaptics_double
  PUBLIC ${PROJECT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/hd_double)
target_link_libraries(hvss_openhaptics_double PUBLIC hvss_client Eigen3::Eigen Threads::Threads)
hvss_add_test(NAME openhaptics_device_test
  SOURCES openhaptics_device_test.cc
  LIBS hvss_openhaptics_double hvss_client
  LABELS unit)
