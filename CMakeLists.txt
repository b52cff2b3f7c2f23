cmake_minimum_required(VERSION 3.22)
project(tacc_swarm_emulator VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(TACC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TACC_WERROR "Treat warnings as errors (CI turns it on)" OFF)
option(TACC_PYTHON "Build the Python package tacc (trainer/python; Debian's pybind11 and numpy)" ON)
option(TACC_FUZZ "Configure the libFuzzer targets of tests/fuzz (clang; tests/fuzz/run_fuzzer.sh)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
if(TACC_WERROR)
  add_compile_options(-Werror)
endif()

include(GNUInstallDirs)
# Position-independent code everywhere: the Python package's extension module (a shared object)
# links the same static libraries as the tools.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
find_package(Protobuf REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# The command-line parser of every tool (header-only; Debian's libcli11-dev): help, defaults,
# usage lines and validation from one table of flags per tool (agent/common/cli_flags.hpp).
find_package(CLI11 2.1 REQUIRED)

# Every executable lands in build/bin, so that tacc_launch finds its siblings.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# tacc_library(NAME sources...): a static library of one folder. Its headers are included as
# spelled from the repository root ("agent/allocation/scoring.hpp"); there is no global include
# path, so a target reaches only the headers of the targets it links. Every library is installed
# and exported (find_package(tacc) from an install prefix).
function(tacc_library name)
  add_library(${name} STATIC ${ARGN})
  add_library(tacc::${name} ALIAS ${name})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # Position-independent code (for the Python module, below) without its price in the tools: GCC
  # would otherwise treat every exported function as interposable and not inline it within its
  # file. With it, tacc_eval's user time equals the non-PIC build's (0.67 s against 0.66 s, 6
  # episodes of swarm_30uav).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${name} PRIVATE -fno-semantic-interposition)
  endif()
  set_property(GLOBAL APPEND PROPERTY TACC_LIBRARIES ${name})
endfunction()

add_subdirectory(idl)
add_subdirectory(agent)
add_subdirectory(channel_emulator)
add_subdirectory(trainer)
add_subdirectory(launch)

# Installation: the tools, the libraries with their headers and a CMake package, and the data
# files (DDS profiles, scenarios, policies) under share/tacc, where the tools look for them
# relative to their own location.
get_property(tacc_libraries GLOBAL PROPERTY TACC_LIBRARIES)
install(TARGETS ${tacc_libraries} tacc_idl tacc_dds_types EXPORT taccTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS tacc_agent tacc_channel tacc_allocate tacc_replay tacc_trainer tacc_eval
  tacc_launch tacc_experiment tacc_sar tacc_security RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir agent channel_emulator trainer launch)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir}
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY ${PROJECT_BINARY_DIR}/idl/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/idl
  FILES_MATCHING PATTERN "*.h")
install(DIRECTORY launch/dds launch/scenarios launch/policies
  DESTINATION ${CMAKE_INSTALL_DATADIR}/tacc)
install(EXPORT taccTargets NAMESPACE tacc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tacc)
include(CMakePackageConfigHelpers)
configure_package_config_file(launch/cmake/taccConfig.cmake.in
  ${PROJECT_BINARY_DIR}/taccConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tacc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/taccConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/taccConfig.cmake ${PROJECT_BINARY_DIR}/taccConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tacc)

if(TACC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TACC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
