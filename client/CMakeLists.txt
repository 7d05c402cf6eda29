# client: device back-ends (simulated PHANToM + hand, replay, OpenHaptics), the local contact
# model, the 1 kHz servo loop with its safety stage and trace writer, and the network side
# (client/network: DDS through common/transport).

# The OpenHaptics back-end is built into hvss-client against the SDK with HVSS_WITH_OPENHAPTICS;
# with or without it, tests/unit/client builds the same file against the HD double
# (tests/support/hd_double/) and runs it, so it compiles in CI.
option(HVSS_WITH_OPENHAPTICS "Build the OpenHaptics (PHANToM) device back-end; needs HD/hd.h" OFF)

add_library(hvss_client STATIC
  device/make_device.cc
  device/replay_device.cc
  device/simulated_phantom.cc
  render/local_contact_model.cc
  render/stiffness_limit.cc
  servo/feedback_watchdog.cc
  servo/force_safety.cc
  servo/passivity_controller.cc
  servo/servo_loop.cc
  servo/trace_writer.cc)
target_include_directories(hvss_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_client PUBLIC hvss_haptics hvss_concurrency hvss_session_values hvss_trace
                      Eigen3::Eigen Threads::Threads)

set(_hvss_openhaptics 0)
if(HVSS_WITH_OPENHAPTICS)
  find_path(OPENHAPTICS_INCLUDE_DIR HD/hd.h HINTS $ENV{OH_SDK_BASE}/include $ENV{3DTOUCH_BASE}/include)
  find_library(OPENHAPTICS_HD_LIBRARY HD HINTS $ENV{OH_SDK_BASE}/lib $ENV{3DTOUCH_BASE}/lib)
  if(OPENHAPTICS_INCLUDE_DIR AND OPENHAPTICS_HD_LIBRARY)
    set(_hvss_openhaptics 1)
    target_sources(hvss_client PRIVATE device/openhaptics_device.cc)
    # PRIVATE: the SDK never leaks into the client's public headers.
    target_include_directories(hvss_client PRIVATE ${OPENHAPTICS_INCLUDE_DIR})
    target_link_libraries(hvss_client PRIVATE ${OPENHAPTICS_HD_LIBRARY})
    message(STATUS "hvss client: OpenHaptics back-end enabled (${OPENHAPTICS_INCLUDE_DIR})")
  else()
    message(WARNING "HVSS_WITH_OPENHAPTICS=ON but HD/hd.h or libHD was not found; the "
                    "'openhaptics' device will report that it is not built in")
  endif()
endif()
target_compile_definitions(hvss_client PRIVATE HVSS_WITH_OPENHAPTICS=${_hvss_openhaptics})

add_library(hvss_client_network STATIC network/client_network.cc network/mesh_json.cc
  network/mesh_receiver.cc)
target_include_directories(hvss_client_network PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_client_network PUBLIC hvss_client hvss_transport Threads::Threads
  nlohmann_json::nlohmann_json)

add_executable(hvss-client app/main.cc)
# hvss_scene_meshes: the scene file and the press_tumour path from its meshes
# (common/scene/press_path.h) for --server runs. No server library: client and server are
# siblings over common/.
target_link_libraries(hvss-client PRIVATE hvss_client hvss_client_network hvss_scene_meshes
                      hvss_cli hvss_realtime nlohmann_json::nlohmann_json)

# hvss-observe: follows a session with no device; ParaView series and PNG snapshots.
add_library(hvss_observe STATIC
  observe/observer.cc
  observe/pvd_series.cc
  observe/scene_topology.cc
  observe/snapshot_renderer.cc)
target_include_directories(hvss_observe PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_observe PUBLIC hvss_client_network hvss_scene_meshes hvss_mesh
                      hvss_transport spdlog::spdlog)
set_source_files_properties(observe/snapshot_renderer.cc PROPERTIES COMPILE_DEFINITIONS
  "HVSS_RENDER_SNAPSHOT_SCRIPT=\"${PROJECT_SOURCE_DIR}/bench/plots/render_snapshot.py\"")

add_executable(hvss-observe app/observe_main.cc)
target_link_libraries(hvss-observe PRIVATE hvss_observe hvss_cli nlohmann_json::nlohmann_json)

# hvss-view: the session live in a browser (docs/VIEW.md).
add_subdirectory(view)
