# Process management shared by the launcher and the trainer's DDS mode.
add_library(tacc_process_lib STATIC processes.cpp)
target_include_directories(tacc_process_lib PUBLIC ${PROJECT_SOURCE_DIR})

# The launcher only starts processes.
add_executable(tacc_launch tacc_launch_main.cpp)
target_link_libraries(tacc_launch PRIVATE tacc_channel_lib tacc_process_lib)

# The search-and-rescue study (section V): tacc_launch runs on the realtime clock per budget.
add_executable(tacc_sar tacc_sar_main.cpp)
target_link_libraries(tacc_sar PRIVATE tacc_agent_lib tacc_process_lib)
add_dependencies(tacc_sar tacc_launch tacc_channel tacc_agent)
