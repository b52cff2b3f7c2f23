# The Python package `tacc` (README.md here): the extension module tacc._core (pybind11) and the
# pure-Python modules beside it, laid out in build/python/tacc so that PYTHONPATH=build/python
# imports it from the build tree; `cmake --install` puts it in <prefix>/${TACC_PYTHON_INSTALL_DIR}.
# Debian's interpreter (/usr/bin/python3, with python3-numpy and python3-pybind11) is the one built
# and tested against, not the first python3 on PATH: pass -DPython3_EXECUTABLE=... to change it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the package is built for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(TACC_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
  "Where cmake --install puts the tacc package, relative to the prefix")
set(TACC_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python PARENT_SCOPE)
set(package_dir ${PROJECT_BINARY_DIR}/python/tacc)

pybind11_add_module(tacc_python_core MODULE NO_EXTRAS tacc_core.cpp)
set_target_properties(tacc_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(tacc_python_core PRIVATE tacc_env tacc_record tacc_evaluation)

set(tacc_python_sources __init__.py cli.py env.py readers.py)
foreach(f ${tacc_python_sources})
  configure_file(tacc/${f} ${package_dir}/${f} COPYONLY)
  list(APPEND tacc_python_files ${package_dir}/${f})
endforeach()

install(TARGETS tacc_python_core LIBRARY DESTINATION ${TACC_PYTHON_INSTALL_DIR}/tacc)
install(FILES ${tacc_python_files} DESTINATION ${TACC_PYTHON_INSTALL_DIR}/tacc)
