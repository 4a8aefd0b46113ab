find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per library folder (src/), plus the physics verification and determinism suites.
add_executable(talus_tests
  analysis/test_deposit.cpp
  analysis/test_field.cpp
  analysis/test_flow_mode.cpp
  analysis/test_profile_compare.cpp
  calibrate/test_lab_tests.cpp
  contact/test_contact_block.cpp
  contact/test_restitution.cpp
  core/test_team_wait.cpp
  core/test_thread_blocks.cpp
  engine/test_contact_pass.cpp
  engine/test_contact_forces.cpp
  geometry/test_stl_flume.cpp
  geometry/test_triangle.cpp
  io/test_archive.cpp
  integrate/test_rigid_block.cpp
  neighbor/test_neighbor_list.cpp
  particles/test_clump_shape.cpp
  run/test_thread_rule.cpp
  scenario/test_clump_insert.cpp
  study/test_foreign_run.cpp
  study/test_input_schemas.cpp
  scenario/test_scenario_errors.cpp
  scenario/test_schema_defaults.cpp
  determinism/test_threads.cpp
  physics/test_impact.cpp
  physics/test_chung_ooi_friction.cpp
  physics/test_incline.cpp
  physics/test_conservation.cpp
  physics/test_walls_domain.cpp
  physics/test_rolling.cpp
  physics/test_liggghts_rolling.cpp
  physics/test_liggghts_walls.cpp
  physics/test_clumps.cpp
  physics/test_meshes.cpp
  test_main.cpp
)
target_link_libraries(talus_tests PRIVATE talus_lib GTest::gtest)
target_include_directories(talus_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(talus_tests PRIVATE TALUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(talus_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli_and_vtk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_cli.sh $<TARGET_FILE:talus>)
set_tests_properties(cli_and_vtk PROPERTIES TIMEOUT 120)
add_test(NAME example_01_smoke COMMAND talus run ${CMAKE_SOURCE_DIR}/examples/01_plane_avalanche/scenario.toml
         --out ${CMAKE_BINARY_DIR}/example_01_smoke --quiet --set time.end_time_s=0.1)
set_tests_properties(example_01_smoke PROPERTIES TIMEOUT 120)
add_test(NAME flume_to_rest COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/flume_rest.sh $<TARGET_FILE:talus>)
set_tests_properties(flume_to_rest PROPERTIES TIMEOUT 600)
add_test(NAME rest_rule_deposit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/rest_rule.sh $<TARGET_FILE:talus>)
set_tests_properties(rest_rule_deposit PROPERTIES TIMEOUT 300)
# `talus run` end to end (run/): the command, its files and VTK read back (io/), a flume to rest.
# The eight paper cases extend the base case and mean what their names say.
add_test(NAME paper_cases_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/paper_cases.sh $<TARGET_FILE:talus>)
set_tests_properties(paper_cases_check PROPERTIES TIMEOUT 120)
# An STL terrain with a flow line: the deposit analysis runs and writes its files.
add_test(NAME example_05_terrain_smoke COMMAND sh -c "$<TARGET_FILE:talus> run ${CMAKE_SOURCE_DIR}/examples/05_terrain_stl/scenario.toml --out ${CMAKE_BINARY_DIR}/example_05_smoke --quiet --set time.end_time_s=0.05 && grep -q max_runout_m ${CMAKE_BINARY_DIR}/example_05_smoke/summary.json && test -s ${CMAKE_BINARY_DIR}/example_05_smoke/deposition_map.csv")
set_tests_properties(example_05_terrain_smoke PROPERTIES TIMEOUT 120)
# docs/scenario.md is generated from the schema the validator uses; it must be up to date.
add_test(NAME docs_scenario_md_current
         COMMAND sh -c "$<TARGET_FILE:talus> keys | diff -u ${CMAKE_SOURCE_DIR}/docs/scenario.md -")
# Includes run one way, down the layers (ARCHITECTURE.md).
add_test(NAME layers_include_graph COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py ${CMAKE_SOURCE_DIR}/src)
# The camera end to end on the small flume, and `talus plot` on its folder.
add_test(NAME camera_and_plot COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_camera.sh $<TARGET_FILE:talus>)
set_tests_properties(camera_and_plot PROPERTIES TIMEOUT 300)
# Checkpoints: SIGKILL at a random moment and --resume give the uninterrupted run's files, bit for bit.
add_test(NAME checkpoint_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_checkpoint.sh $<TARGET_FILE:talus>)
set_tests_properties(checkpoint_resume PROPERTIES TIMEOUT 900)  # 240 s under the sanitizers
# `talus study`: a matrix with seeds, a failing point, SIGKILL and restart, a bad study file.
add_test(NAME study_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_study.sh $<TARGET_FILE:talus>)
set_tests_properties(study_cli PROPERTIES TIMEOUT 900)  # its kill-and-restart parts under the sanitizers
# Every file a user can name, as a device, a FIFO, a folder, a 20 GB sparse file, a link, a name
# too long: a cited input error in under a second (core/input_file.hpp).
add_test(NAME input_files_hostile COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_input_files.sh $<TARGET_FILE:talus>)
set_tests_properties(input_files_hostile PROPERTIES TIMEOUT 300)
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")  # the sanitizers' start-up, not a reader that waits
  set_tests_properties(input_files_hostile PROPERTIES ENVIRONMENT "TALUS_INPUT_MAX_MS=3000")
endif()
# The run folder: one writer (a second run and a resume refused, the first untouched), the
# manifest, every summary key declared (run/run_folder.hpp).
add_test(NAME run_folder_one_writer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_run_folder.sh $<TARGET_FILE:talus>)
set_tests_properties(run_folder_one_writer PROPERTIES TIMEOUT 300)
# docs/run_folder.md, study_keys.md and calibration_keys.md are generated from the declarations
# the run folder, the study and calibrate use; they must be up to date.
foreach(doc run_folder study_keys calibration_keys)
  string(REGEX REPLACE "_keys$" "" flag ${doc})
  string(REPLACE "_" "-" flag ${flag})
  add_test(NAME docs_${doc}_md_current
           COMMAND sh -c "$<TARGET_FILE:talus> keys --${flag} | diff -u ${CMAKE_SOURCE_DIR}/docs/${doc}.md -")
endforeach()
# Golden state hashes of every example and benchmark case, 1 and 2 threads: a change that must
# not move results keeps them all (tests/regression/check_hashes.sh --regenerate to move them).
# Release builds only: under the sanitizers the same runs take ten times as long.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME regression_state_hashes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regression/check_hashes.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(regression_state_hashes PROPERTIES TIMEOUT 600)
endif()
# `talus calibrate` end to end: shape, a rebound evaluation, bad input.
add_test(NAME calibrate_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/test_calibrate.sh $<TARGET_FILE:talus>)
set_tests_properties(calibrate_cli PROPERTIES TIMEOUT 300)

# The fuzz targets (tests/fuzz) without libFuzzer: each replays its committed corpus, so every
# input a campaign found interesting (tools/fuzz.sh) is run again, also under the sanitizers.
foreach(target scenario stl multisphere particle_csv study)
  add_executable(fuzz_replay_${target} fuzz/replay_main.cpp fuzz/fuzz_${target}.cpp)
  target_link_libraries(fuzz_replay_${target} PRIVATE talus_lib)
  add_test(NAME fuzz_corpus_${target} COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  set_tests_properties(fuzz_corpus_${target} PROPERTIES TIMEOUT 600)
endforeach()
add_executable(fuzz_replay_scenario_build fuzz/replay_main.cpp fuzz/fuzz_scenario.cpp)
target_compile_definitions(fuzz_replay_scenario_build PRIVATE TALUS_FUZZ_BUILD)
target_link_libraries(fuzz_replay_scenario_build PRIVATE talus_lib)
add_test(NAME fuzz_corpus_scenario_build COMMAND fuzz_replay_scenario_build ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/scenario_build)
set_tests_properties(fuzz_corpus_scenario_build PROPERTIES TIMEOUT 600)

# The Python module (python/): pytest against the CLI, when the module is built.
if(TARGET _talus)
  add_test(NAME python_module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TALUS_EXE=$<TARGET_FILE:talus>;TALUS_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  add_test(NAME python_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/test_install.sh ${CMAKE_BINARY_DIR})
endif()

# One run over many ranks (engine/decomposition.*): the same bits as one process on 1, 2, 3 and
# 4 ranks (oversubscribed on a 2-core machine), each rank one thread, and 2 ranks × 2 threads.
if(MPI_CXX_FOUND)
  add_executable(talus_rank_tests ranks/test_ranks.cpp)
  target_link_libraries(talus_rank_tests PRIVATE talus_lib GTest::gtest)
  target_include_directories(talus_rank_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(n 1 2 3 4)
    add_test(NAME ranks_${n} COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np ${n}
             $<TARGET_FILE:talus_rank_tests>)
    # OpenMPI keeps its own allocations to the end of the process: LeakSanitizer would count
    # them (the one-process tests check talus' own).
    set_tests_properties(ranks_${n} PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1;ASAN_OPTIONS=detect_leaks=0")
  endforeach()
  # Two threads in each of two ranks (the one-process reference on two threads as well); passive
  # waits, since four threads share two cores.
  add_test(NAME ranks_2x2 COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe -np 2
           $<TARGET_FILE:talus_rank_tests>)
  set_tests_properties(ranks_2x2 PROPERTIES TIMEOUT 600 ENVIRONMENT
    "OMP_NUM_THREADS=2;OMP_WAIT_POLICY=passive;TALUS_RANK_TEST_THREADS=2;ASAN_OPTIONS=detect_leaks=0")
  # `mpirun -np N talus run` writes the folder one process writes (mesh flume, clump flume).
  add_test(NAME ranks_run COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/ranks_run.sh $<TARGET_FILE:talus>)
  set_tests_properties(ranks_run PROPERTIES TIMEOUT 600 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  # A rank that hangs: the job ends with the reason in run.log (RankWatchdog).
  add_test(NAME ranks_hang COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run/ranks_hang.sh $<TARGET_FILE:talus>)
  set_tests_properties(ranks_hang PROPERTIES TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
