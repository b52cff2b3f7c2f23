# Process management shared by the launcher and the trainer's DDS mode: a leaf library.
tacc_library(tacc_process process/processes.cpp)

# The launcher only starts processes.
add_executable(tacc_launch tacc_launch_main.cpp)
target_link_libraries(tacc_launch PRIVATE tacc_engine tacc_process)

# The paper's experiments as orchestrators of the tools above.
# The comparison (Fig. 4): runs tacc_trainer and tacc_eval for every method.
add_executable(tacc_experiment experiments/tacc_experiment_main.cpp)
target_link_libraries(tacc_experiment PRIVATE tacc_scenario tacc_process)
add_dependencies(tacc_experiment tacc_trainer tacc_eval)

# The search-and-rescue study (section V, Fig. 5): tacc_launch on the realtime clock per budget.
add_executable(tacc_sar experiments/tacc_sar_main.cpp)
target_link_libraries(tacc_sar PRIVATE tacc_node tacc_process)
add_dependencies(tacc_sar tacc_launch tacc_channel tacc_agent)
