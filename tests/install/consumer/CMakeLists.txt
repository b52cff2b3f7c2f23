# A project outside the tree that uses the installed emulator through find_package(tacc).
cmake_minimum_required(VERSION 3.22)
project(tacc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(tacc 0.1 REQUIRED)
add_executable(tacc_consumer consumer.cpp)
target_link_libraries(tacc_consumer PRIVATE tacc::tacc_env)
