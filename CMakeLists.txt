# The compiled core of cukekin: nanobind extension modules, built by scikit-build-core.
#
# Kernels are plain C++17 loops over spans (src/core/<family>/), the bindings are one
# thin file per extension module (src/core/bindings/). Nothing here may use
# -march=native: SIMD paths are chosen at run time (see src/core/common/simd.hpp).
cmake_minimum_required(VERSION 3.18...3.31)
project(cukekin_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# Pinocchio, Eigen, Boost and urdfdom come from the cmeel wheels (pin, cmeel-eigen,
# cmeel-urdfdom-headers) of the environment that builds: every `cmeel.prefix` folder on the
# building interpreter's sys.path. Under pip's build isolation the build requirements sit
# in an overlay folder that only sys.path names (not sysconfig's purelib); with
# --no-build-isolation (the Makefile) they sit in the venv's site-packages.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import os, sys; print(';'.join(os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix'))))"
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE CUKEKIN_CMEEL_PREFIXES
  RESULT_VARIABLE CUKEKIN_CMEEL_RESULT)
if(NOT CUKEKIN_CMEEL_RESULT EQUAL 0 OR CUKEKIN_CMEEL_PREFIXES STREQUAL "")
  message(FATAL_ERROR
    "cukekin: no cmeel.prefix folder on ${Python_EXECUTABLE}'s sys.path. The build needs the "
    "pin, cmeel-eigen and cmeel-urdfdom-headers wheels (pyproject.toml's [build-system] "
    "requires): build with `pip install .` (build isolation installs them) or install them "
    "first when you pass --no-build-isolation.")
endif()
message(STATUS "cukekin: cmeel prefixes: ${CUKEKIN_CMEEL_PREFIXES}")
list(APPEND CMAKE_PREFIX_PATH ${CUKEKIN_CMEEL_PREFIXES})

set(CUKEKIN_CORE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/src/core")
find_package(Threads REQUIRED)

# cukekin_extension(<module> <sources>...): one extension module cukekin.<module>.
function(cukekin_extension name)
  nanobind_add_module(${name} NOMINSIZE ${ARGN})
  target_include_directories(${name} PRIVATE "${CUKEKIN_CORE_DIR}")
  target_link_libraries(${name} PRIVATE Threads::Threads)
  target_compile_options(${name} PRIVATE -O3 -Wall -Wextra)
  install(TARGETS ${name} LIBRARY DESTINATION cukekin)
endfunction()

# cukekin_link_pinocchio(<module>): link the pin wheel's C++ library; the module finds
# libpinocchio_*.so beside the Python package at run time (site-packages/cmeel.prefix/lib).
function(cukekin_link_pinocchio name)
  find_package(pinocchio CONFIG REQUIRED)
  target_link_libraries(${name} PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers)
  set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
endfunction()

# cukekin_link_coal(<module>): link the pin wheel's coal (libcoal.so beside Pinocchio's).
function(cukekin_link_coal name)
  find_package(coal CONFIG REQUIRED)
  target_link_libraries(${name} PRIVATE coal::coal)
endfunction()

# The extension modules (each family adds its own line):
cukekin_extension(_ik_core src/core/bindings/ik.cpp src/core/ik/closed_form.cpp)
# No FMA contraction (the same bits on every SIMD width), sqrt without errno (vectorised).
target_compile_options(_ik_core PRIVATE -ffp-contract=off -fno-math-errno)
cukekin_extension(_pin_core src/core/bindings/pin.cpp src/core/pinocchio/arm.cpp
                  src/core/pinocchio/load.cpp src/core/pinocchio/chain.cpp
                  src/core/pinocchio/chain_of.cpp)
cukekin_link_pinocchio(_pin_core)
# Loading runs once per model, and Pinocchio's URDF parser and Boost serialization are the
# slowest code of the build to optimise: -O1 there takes a quarter off its compile.
set_source_files_properties(src/core/pinocchio/load.cpp PROPERTIES COMPILE_OPTIONS "-O1")
# The chain kernels as _kin_core's: no FMA contraction (the same bits on every SIMD width,
# a row alone or in a batch), sincos without errno (vectorised).
set_source_files_properties(src/core/pinocchio/chain.cpp PROPERTIES
                            COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
cukekin_extension(_col_core src/core/bindings/collision.cpp src/core/collision/checker.cpp)
cukekin_link_pinocchio(_col_core)
cukekin_link_coal(_col_core)
cukekin_extension(_kin_core src/core/bindings/kin.cpp src/core/kinematics/cucumber.cpp
                  src/core/kinematics/dh.cpp src/core/motion/cycloid.cpp
                  src/core/motion/topp.cpp)
# -ffp-contract=off: no FMA contraction, so every SIMD clone and the single and batch
# paths give the same bits. The single-configuration (and _ik_core's single-target)
# entry points use numpy's C API.
target_compile_options(_kin_core PRIVATE -ffp-contract=off -fno-math-errno)
cukekin_extension(_motion_core src/core/bindings/motion.cpp src/core/motion/spline.cpp
                  src/core/motion/path_law.cpp src/core/motion/via_plan.cpp
                  src/core/motion/stop_profile.cpp src/core/motion/topp.cpp)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE CUKEKIN_NUMPY_INCLUDE
  RESULT_VARIABLE CUKEKIN_NUMPY_RESULT)
if(NOT CUKEKIN_NUMPY_RESULT EQUAL 0)
  message(FATAL_ERROR "cukekin: numpy's headers are needed (numpy is a build requirement of "
                      "pyproject.toml): ${Python_EXECUTABLE} cannot import numpy")
endif()
target_include_directories(_kin_core PRIVATE "${CUKEKIN_NUMPY_INCLUDE}")
# _ik_core's single target and _pin_core's single configuration (fk1, jacobian1) use
# numpy's C API too.
target_include_directories(_ik_core PRIVATE "${CUKEKIN_NUMPY_INCLUDE}")
target_include_directories(_pin_core PRIVATE "${CUKEKIN_NUMPY_INCLUDE}")
