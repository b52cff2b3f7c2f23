# The UAV. One library target per concern; each names only what it needs, so the build keeps the
# layering: common <- scenario <- allocation <- gate <- node <- dds. Only agent/dds knows DDS.

# Shared utilities of the whole project: errors, flags, JSON output, logging, random streams, the
# tools' version and provenance.
tacc_library(tacc_common
  common/cli_flags.cpp
  common/json_output.cpp
  common/log.cpp
  common/paths.cpp
  common/status.cpp
  common/version.cpp)
target_link_libraries(tacc_common PUBLIC tacc_idl Threads::Threads)
# CLI11 only inside cli_flags.cpp: nothing installed includes it, so find_package(tacc) needs none.
target_link_libraries(tacc_common PRIVATE $<BUILD_INTERFACE:CLI11::CLI11>)
# The version is taken at every build (git describe, or the project version without git), into a
# generated header only common/version.cpp includes; the header changes only when the version does.
set(TACC_VERSION_DIR ${PROJECT_BINARY_DIR}/generated)
add_custom_target(tacc_build_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${TACC_VERSION_DIR}/tacc_build_version.hpp
          -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/common/write_build_version.cmake
  BYPRODUCTS ${TACC_VERSION_DIR}/tacc_build_version.hpp
  VERBATIM)
add_dependencies(tacc_common tacc_build_version)
set_source_files_properties(common/version.cpp PROPERTIES INCLUDE_DIRECTORIES ${TACC_VERSION_DIR})

# The scenario model (section V, Table I): files, validation, resolution per seed, generator.
tacc_library(tacc_scenario scenario/bounded_file.cpp scenario/json_keys.cpp scenario/parameters.cpp
  scenario/scenario.cpp scenario/scenario_family.cpp scenario/scenario_generator.cpp)
target_link_libraries(tacc_scenario PUBLIC tacc_common tacc_idl)

# Task allocation (eq. 1-2, 22-24): scoring, bundles, CBBA/ACBBA consensus, bid messages, SGA.
tacc_library(tacc_allocation
  allocation/allocation_agent.cpp
  allocation/bid_message.cpp
  allocation/consensus_rules.cpp
  allocation/scoring.cpp
  allocation/sga.cpp)
target_link_libraries(tacc_allocation PUBLIC tacc_scenario)

# The communication gate (eq. 3, 9-18 at inference): its kinds and per-node decisions, the
# observation, the policy network and its weights.
tacc_library(tacc_gate
  gate/cliques.cpp
  gate/gate.cpp
  gate/gate_flags.cpp
  gate/gate_policy.cpp
  gate/mlp.cpp
  gate/observation.cpp
  gate/policy_follower.cpp)
target_link_libraries(tacc_gate PUBLIC tacc_allocation Eigen3::Eigen)
# The gate's features count bits on every decision: without this flag std::popcount is a library
# call on x86-64 (measured 3% of a decision). Only these files, so the binaries still start on any
# CPU that has popcnt (every x86-64 since 2008).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mpopcnt TACC_HAVE_MPOPCNT)
if(TACC_HAVE_MPOPCNT)
  set_source_files_properties(gate/observation.cpp gate/cliques.cpp PROPERTIES COMPILE_OPTIONS -mpopcnt)
endif()

# One UAV as a node of the frame protocol: allocation + gate, the same as a process or virtual.
tacc_library(tacc_node node/agent_node.cpp)
target_link_libraries(tacc_node PUBLIC tacc_gate)

# The agent's DDS binding: the only part of agent/ that knows DDS exists. The DDS contract
# (contract.hpp), the participant, the wire conversions, and the agent as a DDS client.
tacc_library(tacc_agent_dds
  dds/agent_client.cpp
  dds/agent_flags.cpp
  dds/contract.cpp
  dds/dds_participant.cpp
  dds/discovery.cpp
  dds/dds_wire.cpp
  dds/security.cpp
  dds/shared_memory.cpp)
target_link_libraries(tacc_agent_dds PUBLIC tacc_node tacc_dds_types)
# The DDS profiles, where data_dir() finds them: build/share/tacc mirrors <prefix>/share/tacc.
add_custom_target(tacc_data ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/launch/dds
          ${PROJECT_BINARY_DIR}/share/tacc/dds
  COMMENT "DDS profiles into share/tacc")
add_dependencies(tacc_agent_dds tacc_data)

add_executable(tacc_agent tacc_agent_main.cpp)
target_link_libraries(tacc_agent PRIVATE tacc_agent_dds)

# A run's DDS Security directory (CA, certificates, signed permissions), for tacc_launch and by hand.
add_executable(tacc_security tacc_security_main.cpp)
target_link_libraries(tacc_security PRIVATE tacc_agent_dds)
