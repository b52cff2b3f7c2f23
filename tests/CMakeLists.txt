find_package(GTest REQUIRED)
include(GoogleTest)

function(tacc_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tacc_trainer_lib GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

tacc_test(agent_tests
  agent/agent_node_test.cpp
  agent/allocation_agent_test.cpp
  agent/bid_message_test.cpp
  agent/bundle_test.cpp
  agent/cliques_test.cpp
  agent/consensus_rules_test.cpp
  agent/gate_policy_test.cpp
  agent/json_output_test.cpp
  agent/mlp_test.cpp
  agent/observation_test.cpp
  agent/policy_follower_test.cpp
  agent/scenario_test.cpp
  agent/scoring_test.cpp
)
tacc_test(trainer_tests
  trainer/baselines_test.cpp
  trainer/experience_test.cpp
  trainer/inprocess_test.cpp
  trainer/mocpo_test.cpp
)
tacc_test(channel_emulator_tests
  channel_emulator/allocation_metrics_test.cpp
  channel_emulator/allocation_oracle_test.cpp
  channel_emulator/frame_engine_test.cpp
  channel_emulator/ground_truth_test.cpp
  channel_emulator/link_model_test.cpp
  channel_emulator/medium_test.cpp
  channel_emulator/tdma_scheduler_test.cpp
)

# Integration tests start real processes; run them alone with `ctest -L integration`.
add_executable(integration_tests integration/tacc_allocate_test.cpp integration/emulation_test.cpp
  integration/remote_node_test.cpp integration/hostile_uplink_test.cpp
  integration/dds_training_test.cpp integration/experiment_test.cpp integration/sar_study_test.cpp)
target_link_libraries(integration_tests PRIVATE tacc_trainer_dds GTest::gtest_main)
target_compile_definitions(integration_tests PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TACC_ALLOCATE_BIN="$<TARGET_FILE:tacc_allocate>" TACC_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(integration_tests tacc_allocate tacc_channel tacc_agent tacc_launch tacc_replay tacc_trainer tacc_eval tacc_experiment tacc_sar)
gtest_discover_tests(integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 120)

# Benchmarks print figures; they are labelled `bench` and not run by `launch/tacc test` or CI.
add_executable(tacc_bench_allocation bench/allocation_bench.cpp)
target_link_libraries(tacc_bench_allocation PRIVATE tacc_channel_lib)
add_test(NAME bench_allocation COMMAND tacc_bench_allocation --seeds 3)
set_tests_properties(bench_allocation PROPERTIES LABELS bench)

add_executable(tacc_bench_emulation bench/emulation_bench.cpp)
target_link_libraries(tacc_bench_emulation PRIVATE tacc_agent_lib)
add_dependencies(tacc_bench_emulation tacc_channel tacc_agent)
add_test(NAME bench_emulation COMMAND tacc_bench_emulation --agents 10,30 --process-frames 500)
set_tests_properties(bench_emulation PROPERTIES LABELS bench)

add_executable(tacc_bench_gate bench/gate_bench.cpp)
target_link_libraries(tacc_bench_gate PRIVATE tacc_trainer_lib)
target_compile_definitions(tacc_bench_gate PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_gate COMMAND tacc_bench_gate --decisions 20000 --episodes 4)
set_tests_properties(bench_gate PROPERTIES LABELS bench)

add_executable(tacc_bench_training bench/training_bench.cpp)
target_link_libraries(tacc_bench_training PRIVATE tacc_trainer_dds)
target_compile_definitions(tacc_bench_training PRIVATE TACC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(tacc_bench_training tacc_agent)
add_test(NAME bench_training COMMAND tacc_bench_training --episodes 4)
set_tests_properties(bench_training PROPERTIES LABELS bench)
