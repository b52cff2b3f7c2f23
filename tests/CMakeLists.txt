find_package(GTest REQUIRED)
include(GoogleTest)

# tacc_test(NAME LIBS target... SOURCES file... [LABELS label...]): one GoogleTest binary that links
# only the libraries it tests, so a test cannot reach past the layer it belongs to.
function(tacc_test name)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(T_LABELS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# Unit tests mirror the tree: tests/<component>/<folder>/<file>_test.cpp tests <component>/<folder>/<file>.
tacc_test(agent_common_tests LIBS tacc_common SOURCES
  agent/common/cli_flags_test.cpp
  agent/common/json_output_test.cpp
  agent/common/status_test.cpp
  agent/common/version_test.cpp)
tacc_test(agent_scenario_tests LIBS tacc_scenario SOURCES
  agent/scenario/parameters_test.cpp
  agent/scenario/scenario_family_test.cpp
  agent/scenario/scenario_input_test.cpp
  agent/scenario/scenario_test.cpp)
tacc_test(agent_allocation_tests LIBS tacc_allocation SOURCES
  agent/allocation/allocation_agent_test.cpp
  agent/allocation/bid_message_test.cpp
  agent/allocation/bundle_test.cpp
  agent/allocation/consensus_rules_test.cpp
  agent/allocation/scoring_test.cpp)
tacc_test(agent_gate_tests LIBS tacc_gate SOURCES
  agent/gate/cliques_test.cpp
  agent/gate/features_test.cpp
  agent/gate/gate_flags_test.cpp
  agent/gate/gate_policy_input_test.cpp
  agent/gate/gate_policy_test.cpp
  agent/gate/gate_policy_ensemble_test.cpp
  agent/gate/gate_test.cpp
  agent/gate/mlp_test.cpp
  agent/gate/observation_test.cpp
  agent/gate/policy_follower_test.cpp)
tacc_test(agent_node_tests LIBS tacc_node SOURCES
  agent/node/agent_node_test.cpp)
# Flags, the contract, the wire bounds, what the client refuses before DDS, and the discovery star
# (its only DDS traffic: a server and a client on loopback).
tacc_test(agent_dds_tests LIBS tacc_agent_dds SOURCES
  agent/dds/agent_client_test.cpp
  agent/dds/agent_flags_test.cpp
  agent/dds/contract_test.cpp
  agent/dds/discovery_test.cpp
  agent/dds/dds_wire_test.cpp)
tacc_test(channel_medium_tests LIBS tacc_medium SOURCES
  channel_emulator/medium/link_model_test.cpp
  channel_emulator/medium/medium_test.cpp
  channel_emulator/medium/tdma_scheduler_test.cpp)
tacc_test(channel_metrics_tests LIBS tacc_metrics SOURCES
  channel_emulator/metrics/allocation_metrics_test.cpp
  channel_emulator/metrics/episode_metrics_test.cpp
  channel_emulator/metrics/ground_truth_test.cpp
  channel_emulator/metrics/run_verdict_test.cpp)
tacc_test(channel_record_tests LIBS tacc_record SOURCES
  channel_emulator/record/allocation_summary_test.cpp
  channel_emulator/record/record_input_test.cpp
  channel_emulator/record/replay_flags_test.cpp)
tacc_test(channel_engine_tests LIBS tacc_engine SOURCES
  channel_emulator/engine/allocate_flags_test.cpp
  channel_emulator/engine/allocation_oracle_test.cpp
  channel_emulator/engine/allocation_run_test.cpp
  channel_emulator/engine/emulation_verdict_test.cpp
  channel_emulator/engine/frame_engine_test.cpp
  channel_emulator/engine/run_scenario_test.cpp
  channel_emulator/engine/start_reading_test.cpp
  channel_emulator/engine/virtual_reference_test.cpp)
# Virtual nodes only, and refusals before DDS: no DDS traffic.
tacc_test(channel_dds_tests LIBS tacc_channel_dds SOURCES
  channel_emulator/dds/channel_flags_test.cpp
  channel_emulator/dds/channel_run_test.cpp)
# The learning tests train small problems to a known answer: seconds each.
tacc_test(trainer_rl_tests LIBS tacc_rl LABELS slow SOURCES
  trainer/rl/actor_update_test.cpp
  trainer/rl/baselines_test.cpp
  trainer/rl/experience_test.cpp
  trainer/rl/minibatches_test.cpp
  trainer/rl/mocpo_test.cpp)
tacc_test(trainer_env_tests LIBS tacc_env SOURCES
  trainer/env/inprocess_test.cpp
  trainer/env/stepped_test.cpp)
tacc_test(trainer_training_tests LIBS tacc_training SOURCES
  trainer/training/checkpoint_test.cpp
  trainer/training/cost_limit_test.cpp
  trainer/training/episode_source_test.cpp
  trainer/training/restarts_test.cpp
  trainer/training/run_files_test.cpp
  trainer/training/selection_test.cpp
  trainer/training/training_flags_test.cpp
  trainer/training/training_log_test.cpp
  trainer/training/training_run_test.cpp)
tacc_test(trainer_eval_tests LIBS tacc_evaluation SOURCES
  trainer/eval/eval_flags_test.cpp
  trainer/eval/evaluation_test.cpp
  trainer/eval/matrix_test.cpp
  trainer/eval/statistics_test.cpp)
tacc_test(launch_process_tests LIBS tacc_process SOURCES
  launch/process/dds_shm_test.cpp
  launch/process/process_runner_test.cpp
  launch/process/processes_test.cpp
  launch/process/supervisor_test.cpp)
tacc_test(launch_run_tests LIBS tacc_launch_run SOURCES
  launch/run/hosts_file_test.cpp
  launch/run/launch_run_test.cpp)
tacc_test(launch_experiments_tests LIBS tacc_experiments tacc_engine SOURCES
  launch/experiments/comparison_writer_test.cpp
  launch/experiments/experiment_options_test.cpp
  launch/experiments/sar_flight_test.cpp)

# Integration tests start real processes; run them alone with `ctest -L integration`.
add_executable(integration_tests integration/tacc_allocate_test.cpp integration/emulation_test.cpp
  integration/remote_node_test.cpp integration/multi_host_test.cpp integration/hostile_uplink_test.cpp
  integration/dds_training_test.cpp integration/experiment_test.cpp integration/sar_study_test.cpp
  integration/run_verdict_test.cpp integration/command_line_test.cpp
  integration/dds_security_test.cpp)
# The tools' flag tables (command_line_test.cpp) come from their libraries.
target_link_libraries(integration_tests PRIVATE tacc_trainer_dds tacc_training tacc_evaluation
  tacc_launch_run tacc_experiments GTest::gtest_main)
target_compile_definitions(integration_tests PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TACC_ALLOCATE_BIN="$<TARGET_FILE:tacc_allocate>" TACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(integration_tests tacc_allocate tacc_channel tacc_agent tacc_launch tacc_replay tacc_trainer tacc_eval tacc_experiment tacc_sar tacc_security)
# The tests that kill a process on purpose (kill -9) leave Fast DDS files in /dev/shm until their
# launcher removes them at the end of the run; every integration test checks at its end that no
# dead file appeared since it began, and one running beside a kill test saw that test's files (and
# failed, or waited 60 s for them). So the kill tests run alone (RUN_SERIAL), the others two at a time.
set(kill_tests
  Emulation.KilledAgentIsNamedInTheSummaryAndTheOthersStillConverge
  Emulation.TheChannelDyingStopsEveryAgent
  ProcessRunVerdict.AKilledAgentMakesTheRunInvalidAndTheTableSaysWhy
  SarStudy.RunsThatAreNotResultsSaySoInTheTablesAndTheStudyExits1
  DdsTraining.AgentKilledDuringTrainingIsNamedAndNothingIsLeftRunning
  DdsTraining.AnAgentKilledInOneOfTwoSwarmsIsNamedAndBothSwarmsGo
  MultiHost.AnAgentKilledOnItsHostIsNamedAndTheOthersConverge
  MultiHost.CtrlCAndADeadChannelTearEveryHostDown)
list(JOIN kill_tests ":" kill_filter)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${kill_filter}"
  PROPERTIES LABELS integration TIMEOUT 120)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${kill_filter}"
  PROPERTIES LABELS integration TIMEOUT 120 RUN_SERIAL TRUE)
# Start-up: a launch that cannot connect every node, and the discovery star in a network namespace
# of its own (label integration). A hundred agent processes running a whole episode is its own
# binary with the label `scale`, not run by `launch/tacc test` or CI: it starts fully in about 4 of
# 5 launches on this 2-core machine (issue 13's 10 of 10 is not met; see the README's start-up table).
foreach(kind integration scale)
  add_executable(${kind}_startup_tests integration/startup_test.cpp)
  target_link_libraries(${kind}_startup_tests PRIVATE tacc_process tacc_scenario GTest::gtest_main)
  target_compile_definitions(${kind}_startup_tests PRIVATE
    TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(${kind}_startup_tests tacc_channel tacc_agent tacc_launch)
endforeach()
gtest_discover_tests(integration_startup_tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "-Startup.HundredAgentProcesses*" PROPERTIES LABELS integration TIMEOUT 300)
gtest_discover_tests(scale_startup_tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "Startup.HundredAgentProcesses*" PROPERTIES LABELS scale TIMEOUT 300)

# Benchmarks print figures; they are labelled `bench` and not run by `launch/tacc test` or CI.
add_executable(tacc_bench_allocation bench/allocation_bench.cpp)
target_link_libraries(tacc_bench_allocation PRIVATE tacc_engine)
add_test(NAME bench_allocation COMMAND tacc_bench_allocation --seeds 3)
set_tests_properties(bench_allocation PROPERTIES LABELS bench)

add_executable(tacc_bench_emulation bench/emulation_bench.cpp)
target_link_libraries(tacc_bench_emulation PRIVATE tacc_scenario)
add_dependencies(tacc_bench_emulation tacc_channel tacc_agent)
add_test(NAME bench_emulation COMMAND tacc_bench_emulation --agents 10,30 --process-frames 500)
set_tests_properties(bench_emulation PROPERTIES LABELS bench)

add_executable(tacc_bench_startup bench/startup_bench.cpp)
target_link_libraries(tacc_bench_startup PRIVATE tacc_process tacc_scenario)
target_compile_definitions(tacc_bench_startup PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tacc_bench_startup tacc_channel tacc_agent tacc_launch)
add_test(NAME bench_startup COMMAND tacc_bench_startup --agents 30,100,200 --tries 10)
set_tests_properties(bench_startup PROPERTIES LABELS bench)

# DDS Security's cost: frames/s, start-up and launch with --security off and on, interleaved.
add_executable(tacc_bench_security bench/security_bench.cpp)
target_link_libraries(tacc_bench_security PRIVATE tacc_process)
target_compile_definitions(tacc_bench_security PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(tacc_bench_security tacc_channel tacc_agent tacc_launch tacc_security)
add_test(NAME bench_security COMMAND tacc_bench_security --pairs 3 --frames 500)
set_tests_properties(bench_security PROPERTIES LABELS bench)

add_executable(tacc_bench_gate bench/gate_bench.cpp)
target_link_libraries(tacc_bench_gate PRIVATE tacc_env)
target_compile_definitions(tacc_bench_gate PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_gate COMMAND tacc_bench_gate --decisions 20000 --episodes 4)
set_tests_properties(bench_gate PROPERTIES LABELS bench)

add_executable(tacc_bench_training bench/training_bench.cpp)
target_link_libraries(tacc_bench_training PRIVATE tacc_trainer_dds)
target_compile_definitions(tacc_bench_training PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tacc_bench_training tacc_agent)
add_test(NAME bench_training COMMAND tacc_bench_training --episodes 4)
set_tests_properties(bench_training PROPERTIES LABELS bench)

# The Python package (trainer/python): pytest from Debian under the interpreter it was built for,
# importing the package from the build tree; it runs tacc_channel and tacc_eval for its
# byte-for-byte comparisons.
if(TACC_PYTHON)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_tests PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;TACC_SOURCE_DIR=${PROJECT_SOURCE_DIR};TACC_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
endif()

# The installed tree: cmake --install, then a project of its own with find_package(tacc), and the
# installed tools run from the prefix (they find their data files relative to themselves).
# With the Python package, the installed `import tacc` too (its interpreter and install folder).
if(TACC_PYTHON)
  set(install_test_python ${Python3_EXECUTABLE} ${TACC_PYTHON_INSTALL_DIR})
endif()
add_test(NAME InstallAndFindPackage
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
    ${install_test_python})
set_tests_properties(InstallAndFindPackage PROPERTIES LABELS "integration;slow" TIMEOUT 600)

# The live view: its feed and server (127.0.0.1 only), --serve on tacc_channel and tacc_replay,
# and the page in Debian's headless Chromium (launch/bootstrap.sh installs it), which saves a
# screenshot into build/live_view/.
add_executable(live_view_tests channel_emulator/live/live_view_test.cpp)
target_link_libraries(live_view_tests PRIVATE tacc_live tacc_process GTest::gtest_main)
target_compile_definitions(live_view_tests PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" TACC_BUILD_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(live_view_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(live_view_tests tacc_channel tacc_replay)
gtest_discover_tests(live_view_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 300)
