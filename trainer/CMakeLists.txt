# The trainer. rl <- env <- dds; training and eval on top.

# Learning (eq. 8-18): experience aggregation, MOCPO and the MARL baselines (one actor update
# each), Adam.
tacc_library(tacc_rl
  rl/a2po.cpp
  rl/algorithm.cpp
  rl/experience.cpp
  rl/mocpo.cpp
  rl/mocpo_actor.cpp
  rl/sequential.cpp
  rl/trust_region.cpp)
target_link_libraries(tacc_rl PUBLIC tacc_gate)

# The in-process environment: episodes of the frame engine with every node virtual.
tacc_library(tacc_env env/inprocess.cpp)
target_link_libraries(tacc_env PUBLIC tacc_rl tacc_engine)

# The actor-learner deployment over DDS: agent processes, experience and weights topics.
tacc_library(tacc_trainer_dds dds/dds_actors.cpp)
target_link_libraries(tacc_trainer_dds PUBLIC tacc_env tacc_channel_dds tacc_process)

add_executable(tacc_trainer tacc_trainer_main.cpp)
target_link_libraries(tacc_trainer PRIVATE tacc_trainer_dds)

add_executable(tacc_eval tacc_eval_main.cpp)
target_link_libraries(tacc_eval PRIVATE tacc_env)
