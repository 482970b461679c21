# The Python module `drcmpc` (docs/python.md): pybind11 bindings over drcmpc::core and drcmpc::io
# (and the trainer, for train() and the fixture model), never over the service. The build tree's
# python/ directory is an importable package directory (PYTHONPATH=build/python); `cmake
# --install` copies the package into DRCMPC_PYTHON_INSTALL_DIR under the prefix.
#
# numpy, pytest and pybind11 come from Debian packages, which install for Debian's interpreter:
# build for /usr/bin/python3 unless told otherwise (-DPython3_EXECUTABLE=...), even when another
# python3 comes first on PATH (pyenv, a virtualenv without numpy).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the drcmpc module is for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# A Python extension is a shared object: the static libraries it embeds must be compiled as
# position-independent code (the programs link the same objects; PIC changes no result).
set_target_properties(drcmpc_core drcmpc_io drcmpc_trainer drcmpc_ipopt_tuning
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(drcmpc_python_package_dir ${CMAKE_CURRENT_BINARY_DIR}/drcmpc)
pybind11_add_module(drcmpc_python MODULE
  src/module.cpp
  src/convert.cpp
  src/errors.cpp
  src/response.cpp
  src/planner.cpp
  src/model.cpp
  src/simulate.cpp
  src/train.cpp)
target_link_libraries(drcmpc_python PRIVATE drcmpc_core drcmpc_io drcmpc_trainer)
# The same Ipopt timers and allocator settings as the drcmpc command, so that a solve from Python
# takes what it takes from the CLI: the module exports Ipopt::CpuTime/SysTime, which Ipopt's
# PLT calls find in the module before libipopt itself (the module is first in its load scope).
target_sources(drcmpc_python PRIVATE $<TARGET_OBJECTS:drcmpc_ipopt_tuning>)
set_target_properties(drcmpc_python PROPERTIES
  OUTPUT_NAME _drcmpc
  LIBRARY_OUTPUT_DIRECTORY ${drcmpc_python_package_dir})

# The pure-Python part of the package, copied beside the extension so that build/python is the
# package as installed.
set(drcmpc_python_files __init__.py __init__.pyi study.py study.pyi py.typed)
foreach(f ${drcmpc_python_files})
  configure_file(drcmpc/${f} ${drcmpc_python_package_dir}/${f} COPYONLY)
endforeach()

# Debian's interpreter looks in PREFIX/lib/python3.X/dist-packages for PREFIX /usr/local (the
# default prefix): `cmake --install build` then makes `python3 -c "import drcmpc"` work. Another
# prefix needs PYTHONPATH=PREFIX/<this directory>.
set(DRCMPC_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the drcmpc Python package, relative to the prefix")
# COMPONENT python: `cmake --install build --component python` installs the package alone.
install(TARGETS drcmpc_python LIBRARY DESTINATION ${DRCMPC_PYTHON_INSTALL_DIR}/drcmpc
        COMPONENT python)
list(TRANSFORM drcmpc_python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/drcmpc/)
install(FILES ${drcmpc_python_files} DESTINATION ${DRCMPC_PYTHON_INSTALL_DIR}/drcmpc
        COMPONENT python)
