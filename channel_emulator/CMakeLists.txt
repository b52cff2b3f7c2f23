# The TDMA medium and the environment. medium <- metrics <- record <- engine <- dds; record <- live.

# The medium (Table I): TDMA scheduling, link model, geometry, the simple media of tacc_allocate.
tacc_library(tacc_medium
  medium/geometry.cpp
  medium/link_model.cpp
  medium/medium.cpp
  medium/tdma_scheduler.cpp)
target_link_libraries(tacc_medium PUBLIC tacc_scenario)

# Ground truth (eq. 3-4, 19-21): conflicts, overhead, convergence, reward, run summaries.
tacc_library(tacc_metrics
  metrics/allocation_metrics.cpp
  metrics/episode_metrics.cpp
  metrics/ground_truth.cpp
  metrics/run_accumulator.cpp
  metrics/run_verdict.cpp)
target_link_libraries(tacc_metrics PUBLIC tacc_node)

# The files a run leaves: frames.csv, summary.json, record.pb (sealed entries, and the checks a
# replay applies to what it reads); tacc_allocate's summary; the replay's flags.
tacc_library(tacc_record record/allocation_summary.cpp record/record_check.cpp record/record_format.cpp
  record/replay_flags.cpp record/run_output.cpp)
target_link_libraries(tacc_record PUBLIC tacc_metrics)

# The frame engine: one TDMA frame per step over hosted nodes; the allocation runner, and
# tacc_allocate's run and flags.
tacc_library(tacc_engine
  engine/allocate_flags.cpp
  engine/allocation_run.cpp
  engine/allocation_runner.cpp
  engine/emulation.cpp
  engine/frame_engine.cpp
  engine/node_host.cpp
  engine/run_flags.cpp
  engine/run_scenario.cpp)
target_link_libraries(tacc_engine PUBLIC tacc_medium tacc_record)

# The channel's DDS host: the frame protocol with agent processes; tacc_channel's run and flags.
tacc_library(tacc_channel_dds dds/channel_dds.cpp dds/channel_flags.cpp dds/channel_run.cpp)
target_link_libraries(tacc_channel_dds PUBLIC tacc_engine tacc_agent_dds)

# The live view (tacc_channel --serve, tacc_replay --serve): the frames as they are recorded,
# served with the page on 127.0.0.1 by cpp-httplib (Debian's libcpp-httplib-dev). The page is
# built into the library from live_view.html.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED cpp-httplib)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/live_view_page.cpp
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/live/live_view.html
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/live_view_page.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/live/embed_page.cmake
  DEPENDS live/live_view.html live/embed_page.cmake
  COMMENT "Embedding the live view's page")
tacc_library(tacc_live live/live_feed.cpp live/live_server.cpp live/live_view.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/live_view_page.cpp)
target_link_libraries(tacc_live PUBLIC tacc_record PRIVATE ${HTTPLIB_LIBRARIES} Threads::Threads)
target_compile_options(tacc_live PRIVATE ${HTTPLIB_CFLAGS_OTHER})

add_executable(tacc_allocate tacc_allocate_main.cpp)
target_link_libraries(tacc_allocate PRIVATE tacc_engine)

add_executable(tacc_channel tacc_channel_main.cpp)
target_link_libraries(tacc_channel PRIVATE tacc_channel_dds tacc_live)

add_executable(tacc_replay tacc_replay_main.cpp)
target_link_libraries(tacc_replay PRIVATE tacc_record tacc_live)
