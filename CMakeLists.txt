# The compiled core of cukekin: one nanobind extension module, cukekin._core, built by
# scikit-build-core.
#
# Kernels are plain C++17 loops over spans (src/core/<family>/), the bindings are one
# thin file per submodule of the extension module (src/core/bindings/). Nothing here may use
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

execute_process(
  COMMAND "${Python_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE CUKEKIN_NUMPY_INCLUDE
  RESULT_VARIABLE CUKEKIN_NUMPY_RESULT)
if(NOT CUKEKIN_NUMPY_RESULT EQUAL 0)
  message(FATAL_ERROR "cukekin: numpy's headers are needed (numpy is a build requirement of "
                      "pyproject.toml): ${Python_EXECUTABLE} cannot import numpy")
endif()

# The kernels, compiled once into one static library that the extension module links. Plain C++: no Python, no nanobind, no numpy.
find_package(pinocchio CONFIG REQUIRED)
find_package(coal CONFIG REQUIRED)
# assimp (coal's dependency, in the pin wheel's prefix): mesh files read through our IOSystem.
find_package(assimp CONFIG REQUIRED)
set(CUKEKIN_KERNELS  # by family: ik, kinematics, motion, pinocchio, collision
    src/core/ik/closed_form.cpp src/core/kinematics/cucumber.cpp src/core/kinematics/dh.cpp
    src/core/motion/cycloid.cpp src/core/motion/topp.cpp src/core/motion/spline.cpp
    src/core/motion/path_law.cpp src/core/motion/via_plan.cpp src/core/motion/stop_profile.cpp
    src/core/pinocchio/arm.cpp src/core/pinocchio/load.cpp src/core/pinocchio/chain.cpp
    src/core/pinocchio/chain_of.cpp src/core/collision/checker.cpp
    src/core/collision/shapes.cpp src/core/collision/bounds.cpp src/core/collision/spheres.cpp
    src/core/collision/queries.cpp src/core/collision/pairs.cpp
    src/core/collision/fused.cpp src/core/collision/fused_of.cpp src/core/collision/inner.cpp
    src/core/collision/mesh_file.cpp src/core/plan/motion.cpp src/core/plan/rrt_connect.cpp
    src/core/plan/shortcut.cpp src/core/common/output_pool.cpp)
add_library(cukekin_kernels STATIC ${CUKEKIN_KERNELS})
set_target_properties(cukekin_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(cukekin_kernels PUBLIC "${CUKEKIN_CORE_DIR}")
target_compile_options(cukekin_kernels PRIVATE -O3 -Wall -Wextra)
target_link_libraries(cukekin_kernels PUBLIC Threads::Threads)
# Pinocchio's and coal's headers for the kernels that use them; their libraries are linked
# by the extension module.
foreach(dep pinocchio::pinocchio_default pinocchio::pinocchio_parsers coal::coal assimp::assimp)
  target_include_directories(cukekin_kernels SYSTEM PRIVATE
                             $<TARGET_PROPERTY:${dep},INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_definitions(cukekin_kernels PRIVATE
                             $<TARGET_PROPERTY:${dep},INTERFACE_COMPILE_DEFINITIONS>)
  target_compile_options(cukekin_kernels PRIVATE $<TARGET_PROPERTY:${dep},INTERFACE_COMPILE_OPTIONS>)
endforeach()
# -ffp-contract=off: no FMA contraction, so every SIMD clone and the single and batch
# paths give the same bits; -fno-math-errno: sqrt and sincos vectorised. The binding
# files of the ik and kin submodules inline kernel code too: they get the same options.
set(CUKEKIN_EXACT_OPTIONS -ffp-contract=off -fno-math-errno)
set_source_files_properties(
  src/core/ik/closed_form.cpp src/core/kinematics/cucumber.cpp src/core/kinematics/dh.cpp
  src/core/motion/cycloid.cpp src/core/motion/topp.cpp src/core/pinocchio/chain.cpp
  src/core/collision/fused.cpp
  src/core/bindings/ik.cpp src/core/bindings/kin.cpp
  PROPERTIES COMPILE_OPTIONS "${CUKEKIN_EXACT_OPTIONS}")
# Loading runs once per model, and Pinocchio's URDF parser and Boost serialization are the
# slowest code of the build to optimise: -O1 there takes a quarter off its compile. The
# chain read off a loaded model (chain_of.cpp, once per model too): a fifth (21 -> 17 CPU-s).
set_source_files_properties(src/core/pinocchio/load.cpp src/core/pinocchio/chain_of.cpp
                            PROPERTIES COMPILE_OPTIONS "-O1")

# The extension module: one submodule per binding file (src/core/bindings/core.cpp holds
# the NB_MODULE). It finds the pin wheel's libpinocchio_*.so, libcoal.so and libassimp.so
# beside the Python package at run time (site-packages/cmeel.prefix/lib).
nanobind_add_module(_core NOMINSIZE
  src/core/bindings/core.cpp src/core/bindings/ik.cpp src/core/bindings/kin.cpp
  src/core/bindings/robot.cpp src/core/bindings/collision.cpp src/core/bindings/motion.cpp
  src/core/bindings/plan.cpp)
target_include_directories(_core PRIVATE "${CUKEKIN_CORE_DIR}" "${CUKEKIN_NUMPY_INCLUDE}")
target_link_libraries(_core PRIVATE cukekin_kernels pinocchio::pinocchio_default
                      pinocchio::pinocchio_parsers coal::coal assimp::assimp)
target_compile_options(_core PRIVATE -O3 -Wall -Wextra)
set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
install(TARGETS _core LIBRARY DESTINATION cukekin)
