# The UAV: scenario model, scoring, bundle construction, consensus, bid messages.
add_library(tacc_agent_lib STATIC
  agent_node.cpp
  allocation_agent.cpp
  cli_flags.cpp
  json_output.cpp
  gate_policy.cpp
  policy_follower.cpp
  mlp.cpp
  observation.cpp
  bid_message.cpp
  cliques.cpp
  consensus_rules.cpp
  scenario.cpp
  scenario_generator.cpp
  scoring.cpp
  sga.cpp
)
target_link_libraries(tacc_agent_lib PUBLIC tacc_idl Eigen3::Eigen)
# The gate's features count bits on every decision: without this flag std::popcount is a library
# call on x86-64 (measured 3% of a decision). Only these files, so the binaries still start on any
# CPU that has popcnt (every x86-64 since 2008).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mpopcnt TACC_HAVE_MPOPCNT)
if(TACC_HAVE_MPOPCNT)
  set_source_files_properties(observation.cpp cliques.cpp PROPERTIES COMPILE_OPTIONS -mpopcnt)
endif()

# The agent's DDS binding: the only part of agent/ that knows DDS exists.
add_library(tacc_agent_dds STATIC dds_participant.cpp dds_wire.cpp)
target_link_libraries(tacc_agent_dds PUBLIC tacc_agent_lib tacc_dds_types)
target_compile_definitions(tacc_agent_dds PRIVATE
  TACC_DEFAULT_DDS_PROFILE="${PROJECT_SOURCE_DIR}/launch/dds/tacc_profiles.xml"
  TACC_DDS_QOS_FILE="${PROJECT_SOURCE_DIR}/launch/dds/tacc_qos.xml")

add_executable(tacc_agent tacc_agent_main.cpp)
target_link_libraries(tacc_agent PRIVATE tacc_agent_dds)
