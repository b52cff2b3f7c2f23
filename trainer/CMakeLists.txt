# The trainer: experience aggregation (splice, pad, discard), the in-process environments, MOCPO.
add_library(tacc_trainer_lib STATIC baselines.cpp experience.cpp inprocess.cpp mocpo.cpp)
target_link_libraries(tacc_trainer_lib PUBLIC tacc_channel_lib)

# The actor-learner deployment over DDS: agent processes, experience and weights topics.
add_library(tacc_trainer_dds STATIC dds_actors.cpp)
target_link_libraries(tacc_trainer_dds PUBLIC tacc_trainer_lib tacc_channel_dds tacc_agent_dds
                      tacc_process_lib)

add_executable(tacc_trainer tacc_trainer_main.cpp)
target_link_libraries(tacc_trainer PRIVATE tacc_trainer_lib tacc_trainer_dds)

add_executable(tacc_eval tacc_eval_main.cpp)
target_link_libraries(tacc_eval PRIVATE tacc_trainer_lib)

# The paper's comparison: runs tacc_trainer and tacc_eval for every method.
add_executable(tacc_experiment tacc_experiment_main.cpp)
target_link_libraries(tacc_experiment PRIVATE tacc_agent_lib tacc_process_lib)
add_dependencies(tacc_experiment tacc_trainer tacc_eval)
