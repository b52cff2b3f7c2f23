# Process management shared by the launcher, the experiments, the trainer's DDS mode and the
# integration tests: domain locks, children and their supervision, a program runner.
tacc_library(tacc_process process/dds_shm.cpp process/processes.cpp process/process_runner.cpp
  process/supervisor.cpp)
target_link_libraries(tacc_process PUBLIC tacc_common)

# The hosts file of a multi-host run and the remote command lines made from it: tacc_launch's and
# the trainer's DDS mode's.
tacc_library(tacc_hosts run/hosts_file.cpp)
target_link_libraries(tacc_hosts PUBLIC tacc_scenario tacc_process)

# One emulation run: the channel and the agent processes under supervision, the summary table.
tacc_library(tacc_launch_run run/launch_flags.cpp run/launch_run.cpp run/summary_table.cpp)
target_link_libraries(tacc_launch_run PUBLIC tacc_engine tacc_process tacc_hosts)

# The launcher only starts processes.
add_executable(tacc_launch tacc_launch_main.cpp)
target_link_libraries(tacc_launch PRIVATE tacc_launch_run)

# The paper's experiments as orchestrators of the tools above: the comparison (Fig. 4: tacc_trainer
# and tacc_eval for every method) and the search-and-rescue study (section V, Fig. 5: tacc_launch
# on the realtime clock per budget, the allocation flown), with their writers.
tacc_library(tacc_experiments
  experiments/comparison_writer.cpp
  experiments/experiment_flags.cpp
  experiments/experiment_methods.cpp
  experiments/experiment_run.cpp
  experiments/sar_flight.cpp
  experiments/sar_pictures.cpp
  experiments/sar_report.cpp
  experiments/sar_study.cpp)
target_link_libraries(tacc_experiments PUBLIC tacc_node tacc_process tacc_training)

add_executable(tacc_experiment experiments/tacc_experiment_main.cpp)
target_link_libraries(tacc_experiment PRIVATE tacc_experiments)
add_dependencies(tacc_experiment tacc_trainer tacc_eval)

add_executable(tacc_sar experiments/tacc_sar_main.cpp)
target_link_libraries(tacc_sar PRIVATE tacc_experiments)
add_dependencies(tacc_sar tacc_launch tacc_channel tacc_agent)
