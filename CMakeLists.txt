cmake_minimum_required(VERSION 3.20)
project(talus VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TALUS_BUILD_TESTS "Build the test suite" ON)
option(TALUS_BUILD_BENCH "Build the benchmarks" ON)
option(TALUS_FUZZ "Build the libFuzzer targets (clang; tools/fuzz.sh)" OFF)
option(TALUS_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)  # reading JSON: summaries, manifests (writing is io/json)
# MPI for one run over many ranks (core/comm.cpp, engine/decomposition.*) and for studies over
# many machines (study/ranks.cpp); without it a run and a study run on one.
option(TALUS_MPI "Studies across machines with MPI (mpirun -np N talus study), when MPI is found" ON)
if(TALUS_MPI AND NOT TALUS_FUZZ)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only
  find_package(MPI COMPONENTS CXX QUIET)
endif()

# Bitwise reproducibility across thread counts and builds: no fused multiply-add contraction,
# no fast-math reassociation.
set(TALUS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# -fno-math-errno only drops the errno bookkeeping of sqrt (results are bitwise the same).
set(TALUS_FP -ffp-contract=off -fno-fast-math -fno-math-errno)
if(TALUS_NATIVE)
  list(APPEND TALUS_FP -march=native)
endif()

configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/talus/version.hpp @ONLY)
# The base case is compiled in; re-configure when the example changes.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS examples/06_paper_base/scenario.toml)
file(READ examples/06_paper_base/scenario.toml TALUS_BASE_CASE_TOML)
configure_file(src/scenario/base_case.hpp.in ${CMAKE_BINARY_DIR}/generated/talus/base_case.hpp @ONLY)

set(TALUS_LIB_SOURCES
  src/core/error.cpp
  src/core/input_file.cpp
  src/contact/contact_block.cpp
  src/contact/hertz_mindlin.cpp
  src/contact/linear_spring_dashpot.cpp
  src/contact/material.cpp
  src/contact/restitution.cpp
  src/integrate/rigid_body.cpp
  src/integrate/body_pass.cpp
  src/integrate/verlet.cpp
  src/particles/particles.cpp
  src/particles/bodies.cpp
  src/particles/sphere_union.cpp
  src/particles/clump_template.cpp
  src/neighbor/neighbor_list.cpp
  src/engine/simulation.cpp
  src/engine/decomposition.cpp
  src/engine/state_io.cpp
  src/engine/forces.cpp
  src/engine/team_steps.cpp
  src/engine/contact_forces.cpp
  src/engine/faults.cpp
  src/engine/observables.cpp
  src/run/runner.cpp
  src/run/step_loop.cpp
  src/run/ranks_run.cpp
  src/run/run_folder.cpp
  src/run/protocol.cpp
  src/run/frames.cpp
  src/run/report.cpp
  src/run/camera.cpp
  src/run/checkpoint.cpp
  src/run/thread_governor.cpp
  src/calibrate/calibrate.cpp
  src/calibrate/measurements.cpp
  src/calibrate/lab_tests.cpp
  src/calibrate/shape_fit.cpp
  src/study/plan.cpp
  src/study/results.cpp
  src/study/scheduler.cpp
  src/study/study.cpp
  src/scenario/schema.cpp
  src/scenario/scenario.cpp
  src/scenario/load.cpp
  src/scenario/cross_check.cpp
  src/scenario/extract.cpp
  src/scenario/extract_bodies.cpp
  src/scenario/extract_run.cpp
  src/scenario/extract_walls.cpp
  src/scenario/insertion.cpp
  src/scenario/placement.cpp
  src/scenario/build.cpp
  src/scenario/timestep.cpp
  src/io/atomic_file.cpp
  src/io/vtk.cpp
  src/io/stl.cpp
  src/io/stream_file.cpp
  src/io/archive.cpp
  src/io/toml_schema.cpp
  src/io/folder_lock.cpp
  src/geometry/mesh.cpp
  src/geometry/flume.cpp
  src/analysis/deposit.cpp
  src/analysis/field.cpp
  src/analysis/flow_mode.cpp
  src/analysis/profile_compare.cpp
  src/io/json.cpp
  src/io/particle_csv.cpp
  src/core/team_wait.cpp
)
# Code that runs once per run or study (the command line, input reading and checking, the
# scenario's set-up, run folders, studies' planning and results, calibration's bookkeeping) is
# compiled at -O1 in Release: a quarter less compile time for it, and a fresh clone's first
# command waits on the build (bench/JOURNAL.md). The steps, the fill, the observers, the
# writers of frames and the lab tests (which look at their rock every few steps) keep -O3. Without -ffast-math the level changes no result (IEEE arithmetic,
# contraction off): the golden state hashes are the check.
set(TALUS_COLD_SOURCES
  apps/talus/main.cpp
  src/core/error.cpp src/core/input_file.cpp
  src/study/plan.cpp src/study/results.cpp src/study/scheduler.cpp src/study/study.cpp src/study/ranks.cpp
  src/calibrate/calibrate.cpp src/calibrate/measurements.cpp
  src/scenario/schema.cpp src/scenario/scenario.cpp src/scenario/load.cpp src/scenario/cross_check.cpp
  src/scenario/extract.cpp src/scenario/extract_bodies.cpp src/scenario/extract_run.cpp
  src/scenario/extract_walls.cpp src/scenario/build.cpp src/scenario/timestep.cpp
  src/run/run_folder.cpp src/run/protocol.cpp src/run/ranks_run.cpp src/run/report.cpp src/run/runner.cpp
  src/io/toml_schema.cpp src/io/json.cpp src/io/folder_lock.cpp
)
set_source_files_properties(${TALUS_COLD_SOURCES} PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O1>")

# The library, as `name`: talus_lib for the programs; talus_lib_pic, position-independent, for
# the Python module (python/), so that the programs' code is not compiled for a shared object.
function(talus_library name pic)
  list(TRANSFORM TALUS_LIB_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE sources)
  set(here ${PROJECT_SOURCE_DIR})  # the function is called from python/ too
  add_library(${name} STATIC ${sources})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ${pic})
  if(pic)
    # Position-independent code calls its own functions through the PLT, as if another library
    # could replace them: none can (the module links it statically and exports none of it), so
    # its calls are direct and inlined as in the programs (bench/python_vs_cli.sh).
    target_compile_options(${name} PRIVATE -fno-semantic-interposition)
    set_target_properties(${name} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  endif()
  if(MPI_CXX_FOUND)
    # Only ranks.cpp and comm.cpp see mpi.h; the rest of the library compiles as without MPI.
    add_library(${name}_ranks OBJECT ${here}/src/study/ranks.cpp ${here}/src/core/comm.cpp)
    set_target_properties(${name}_ranks PROPERTIES POSITION_INDEPENDENT_CODE ${pic})
    target_include_directories(${name}_ranks PRIVATE ${here}/include ${here}/src ${CMAKE_BINARY_DIR}/generated)
    target_compile_options(${name}_ranks PRIVATE ${TALUS_FP} ${TALUS_WARNINGS})
    target_compile_definitions(${name}_ranks PRIVATE TALUS_HAVE_MPI)
    target_link_libraries(${name}_ranks PRIVATE MPI::MPI_CXX)
    target_sources(${name} PRIVATE $<TARGET_OBJECTS:${name}_ranks>)
    target_link_libraries(${name} PRIVATE $<LINK_ONLY:MPI::MPI_CXX>)
  else()
    target_sources(${name} PRIVATE ${here}/src/study/ranks.cpp ${here}/src/core/comm.cpp)
  endif()
  target_include_directories(${name} PUBLIC ${here}/include ${here}/src ${CMAKE_BINARY_DIR}/generated)
  target_compile_options(${name} PUBLIC ${TALUS_FP} PRIVATE ${TALUS_WARNINGS})
  target_link_libraries(${name} PUBLIC tomlplusplus::tomlplusplus fmt::fmt Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
  if(TALUS_FUZZ)
    # A fuzz campaign runs one thread: the omp_* runtime only, no pragmas (clang reads gcc's
    # orphaned worksharing reductions more strictly; tools/fuzz.sh).
    find_library(TALUS_LIBOMP omp PATHS /usr/lib/llvm-14/lib REQUIRED)
    target_link_libraries(${name} PUBLIC ${TALUS_LIBOMP})
    target_compile_options(${name} PUBLIC -Wno-unknown-pragmas)
  else()
    target_link_libraries(${name} PUBLIC OpenMP::OpenMP_CXX)
  endif()
endfunction()
talus_library(talus_lib OFF)
set_target_properties(talus_lib PROPERTIES OUTPUT_NAME talus)
if(MPI_CXX_FOUND)
  message(STATUS "talus: studies across machines with MPI ${MPI_CXX_VERSION}")
else()
  message(STATUS "talus: no MPI found (libopenmpi-dev): studies run on one machine")
endif()

# The command line's own file compiles beside the library's, needing only headers: a target
# linked to the library would wait for all of it (the Makefile generator), one core idle for
# its 10 s at the end of `tools/setup.sh talus`.
add_library(talus_cli OBJECT apps/talus/main.cpp)
target_include_directories(talus_cli PRIVATE include src ${CMAKE_BINARY_DIR}/generated)
target_compile_options(talus_cli PRIVATE ${TALUS_FP} ${TALUS_WARNINGS})
target_compile_definitions(talus_cli PRIVATE TALUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(talus_cli PRIVATE tomlplusplus::tomlplusplus fmt::fmt Eigen3::Eigen CLI11::CLI11)
if(NOT TALUS_FUZZ)  # a fuzz build's OpenMP runtime comes with talus_lib (below)
  target_link_libraries(talus_cli PRIVATE OpenMP::OpenMP_CXX)
endif()
add_executable(talus $<TARGET_OBJECTS:talus_cli>)
target_link_libraries(talus PRIVATE talus_lib)
# `talus plot` runs this copy, beside the executable.
configure_file(tools/talus_plot.py ${CMAKE_BINARY_DIR}/talus_plot.py COPYONLY)
foreach(part __init__ common folders run study calibration)  # its package, beside it (tools/talusplot; folders.py is the Python module's reader)
  configure_file(tools/talusplot/${part}.py ${CMAKE_BINARY_DIR}/talusplot/${part}.py COPYONLY)
endforeach()

# Fuzz campaigns (tools/fuzz.sh; clang only): every file of the library built with libFuzzer's
# coverage and ASan + UBSan, one fuzz_<target> per reader in tests/fuzz.
if(TALUS_FUZZ)
  set(TALUS_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(talus_lib PRIVATE ${TALUS_FUZZ_FLAGS})
  target_link_options(talus_lib INTERFACE -fsanitize=address,undefined)
  foreach(target scenario stl multisphere particle_csv study)
    add_executable(fuzz_${target} tests/fuzz/fuzz_${target}.cpp)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${target} PRIVATE talus_lib)
  endforeach()
  add_executable(fuzz_scenario_build tests/fuzz/fuzz_scenario.cpp)
  target_compile_options(fuzz_scenario_build PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_scenario_build PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_scenario_build PRIVATE talus_lib)
  target_compile_definitions(fuzz_scenario PRIVATE TALUS_FUZZ_STRUCTURED)
  target_compile_definitions(fuzz_scenario_build PRIVATE TALUS_FUZZ_STRUCTURED TALUS_FUZZ_BUILD)
endif()

# The Python module (python/, docs/python.md): with pybind11 (pybind11-dev) for Debian's
# /usr/bin/python3; not under the sanitizers, whose runtime a Python interpreter does not load.
option(TALUS_PYTHON "Build the talus Python module, when pybind11 is found" ON)
if(TALUS_PYTHON AND NOT TALUS_FUZZ AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is for (Debian's: numpy, pandas)")
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "talus: no pybind11 (pybind11-dev) or Python headers (python3-dev): no Python module")
  endif()
endif()

if(TALUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TALUS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
