# The trainer. rl <- env <- {dds, training, eval}; the tacc_trainer and tacc_eval mains on top.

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
tacc_library(tacc_env env/episode_scenarios.cpp env/inprocess.cpp env/stepped.cpp)
target_link_libraries(tacc_env PUBLIC tacc_rl tacc_engine)

# The actor-learner deployment over DDS: agent processes, experience and weights topics.
tacc_library(tacc_trainer_dds dds/dds_actors.cpp)
target_link_libraries(tacc_trainer_dds PUBLIC tacc_env tacc_channel_dds tacc_process tacc_hosts)

# A training run: c_sup, checkpoints, checkpoint selection, the iteration loop over an episode
# source (in process here; the DDS deployment plugs in through RemoteEpisodes). Free of DDS.
tacc_library(tacc_training
  training/checkpoint.cpp
  training/cost_limit.cpp
  training/episode_source.cpp
  training/run_files.cpp
  training/run_settings.cpp
  training/restarts.cpp
  training/selection.cpp
  training/training_flags.cpp
  training/training_log.cpp
  training/training_run.cpp)
target_link_libraries(tacc_training PUBLIC tacc_env)

# Evaluation against ACBBA on a seed range, the hold-out matrix, and the statistics of per-seed
# results (mean, 95% CI).
tacc_library(tacc_evaluation eval/eval_flags.cpp eval/evaluation.cpp eval/matrix.cpp
  eval/statistics.cpp)
target_link_libraries(tacc_evaluation PUBLIC tacc_env)

add_executable(tacc_trainer tacc_trainer_main.cpp)
target_link_libraries(tacc_trainer PRIVATE tacc_training tacc_trainer_dds)

add_executable(tacc_eval tacc_eval_main.cpp)
target_link_libraries(tacc_eval PRIVATE tacc_evaluation)

# The Python package `tacc` (trainer/python/README.md): the stepped environment and the readers.
if(TACC_PYTHON)
  add_subdirectory(python)
endif()
