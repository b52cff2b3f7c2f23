# libFuzzer targets, one per reader of untrusted files (and the bid decoder). Only configured with
# -DTACC_FUZZ=ON in a build directory of their own, compiled by clang with
# -fsanitize=fuzzer-no-link,address,undefined (tests/fuzz/run_fuzzer.sh does all of it). Each
# links only the library of its reader.
function(tacc_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

tacc_fuzzer(scenario_fuzz LIBS tacc_scenario SOURCES scenario_fuzz.cpp)
tacc_fuzzer(policy_fuzz LIBS tacc_gate SOURCES policy_fuzz.cpp)
tacc_fuzzer(record_fuzz LIBS tacc_record SOURCES record_fuzz.cpp)
# The checkpoint reader (trainer/training/checkpoint.cpp) with the training library it belongs to:
# it checks the run settings, whose names (rewards, algorithms, aggregations) live there.
tacc_fuzzer(checkpoint_fuzz LIBS tacc_training SOURCES checkpoint_fuzz.cpp)
tacc_fuzzer(bid_message_fuzz LIBS tacc_allocation SOURCES bid_message_fuzz.cpp)
