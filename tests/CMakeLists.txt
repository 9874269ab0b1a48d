find_package(GTest REQUIRED)
include(GoogleTest)

# Pure C++ host tests: run once.
add_executable(memtube_host_tests
  test_lattice.cpp
  test_closed_meshes.cpp
  test_topology_validator.cpp
  test_spectrum.cpp
  test_run_config.cpp
  test_results_file.cpp
  test_harmonic_insertion.cpp
  test_analysis.cpp
  test_mbar.cpp
  test_autocorrelation.cpp
  test_staged_estimate.cpp
  test_ladder_spacing.cpp
  test_replica_flow.cpp
  test_window_autocorrelation.cpp
  test_estimate_agreement.cpp
  test_thermodynamic_integration.cpp
  test_convergence_advice.cpp
  test_bar.cpp
  test_record_partition.cpp
  test_coupling_distribution.cpp)
target_link_libraries(memtube_host_tests PRIVATE memtube_analysis GTest::gtest_main)
# The analysis tables' internal header (host/analysis/analysis_point.hpp) for their tests.
target_include_directories(memtube_host_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(memtube_host_tests PRIVATE MEMTUBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(memtube_host_tests DISCOVERY_MODE PRE_TEST TEST_PREFIX "host."
                     PROPERTIES LABELS unit)

# Kokkos tests: one source per topic, typed over every enabled execution space, registered at 1
# and 2 host threads (OpenMP); Serial runs in both and anchors the bitwise comparisons.
add_executable(memtube_tests
  kokkos_test_main.cpp
  test_meshes.cpp
  test_geometry_sphere.cpp
  test_geometry_planar.cpp
  test_energy.cpp
  test_reproducibility.cpp
  test_move_energies.cpp
  test_sampler.cpp
  test_field_columns.cpp
  test_detailed_balance.cpp
  test_team_checkerboard.cpp
  test_move_locality.cpp
  test_widom.cpp
  test_test_area.cpp
  test_undulation_moves.cpp
  test_bump_moves.cpp
  test_box_moves.cpp
  test_staged_insertion.cpp
  test_run_driver.cpp)
target_link_libraries(memtube_tests PRIVATE memtube_core memtube_analysis GTest::gtest ${HDF5_HL_LIBRARIES}
                      ${HDF5_C_LIBRARIES})
# The HDF5 C API, to read and set a results file's attributes beside memtube's own reader.
target_include_directories(memtube_tests PRIVATE ${HDF5_INCLUDE_DIRS})
memtube_kokkos_target(memtube_tests)
# The chain tests made of many small kernels (detailed balance, window exchange, staged runs) run alone
# (RUN_SERIAL): under ctest -j2 two 2-thread OpenMP processes on 2 cores wait out each other's
# time slices at every barrier, which took those tests from 0.2 s to minutes (OMP_WAIT_POLICY=
# PASSIVE does not help: it slows every other OpenMP test tenfold).
set(memtube_serial_tests "DetailedBalance*:TeamCheckerboard*:StagedInsertion*:RunDriver.StagedInsertion*:RunDriver.Checkpoints*:UndulationMoves*:BumpMoves*:BoxMoves*")
# Kokkos::Serial is the first type of every typed suite (include/memtube/backends.hpp), so its
# instances are "Suite/0.Test": they run once, at one thread (a thread count cannot change them).
# The long statistical chains carry the label `long` (ctest -L long; .ci/run runs them after the
# README's test command): every test still runs in CI, and the unit label stays short.
set(memtube_long_tests "*.TenThousandStepsKeepEveryInvariant:*.CutoffFieldMovesKeepCachesExact:*.ExchangesOnTheProteinCheckerboardKeepBoltzmannWeights:*.ManyCellsSampleTheSameEquilibriumAsTwoByTwo:*.AFlatMembraneSamplesTheExactDistributionOfItsProjectedArea")
# A 2-thread test holds both cores (PROCESSORS 2): ctest -j2 runs nothing beside it, so no two
# OpenMP processes wait out each other's time slices (measured on a fresh clone: the frame-tension
# run test took 74 s beside another test, 7 s alone).
foreach(threads 1 2)
  set(memtube_not_again "")
  set(memtube_long_filter "${memtube_long_tests}")
  if(threads EQUAL 2)
    set(memtube_not_again ":*/0.*")
    set(memtube_long_filter "${memtube_long_tests}-*/0.*")
  endif()
  gtest_discover_tests(memtube_tests DISCOVERY_MODE PRE_TEST TEST_PREFIX "threads${threads}."
                       TEST_FILTER "-${memtube_serial_tests}:${memtube_long_tests}${memtube_not_again}"
                       EXTRA_ARGS --kokkos-num-threads=${threads}
                       PROPERTIES LABELS unit PROCESSORS ${threads} ENVIRONMENT "OMP_PROC_BIND=false")
  gtest_discover_tests(memtube_tests DISCOVERY_MODE PRE_TEST TEST_PREFIX "threads${threads}."
                       TEST_FILTER "${memtube_serial_tests}-${memtube_long_tests}${memtube_not_again}"
                       EXTRA_ARGS --kokkos-num-threads=${threads}
                       PROPERTIES LABELS unit RUN_SERIAL TRUE
                                  ENVIRONMENT "OMP_PROC_BIND=false")
  gtest_discover_tests(memtube_tests DISCOVERY_MODE PRE_TEST TEST_PREFIX "threads${threads}."
                       TEST_FILTER "${memtube_long_filter}"
                       EXTRA_ARGS --kokkos-num-threads=${threads}
                       PROPERTIES LABELS long RUN_SERIAL TRUE TIMEOUT 1200
                                  ENVIRONMENT "OMP_PROC_BIND=false")
endforeach()

# Long physics validation runs (label validate; `ctest -L validate`), not part of CI.
add_executable(memtube_validate kokkos_test_main.cpp validate_membrane.cpp validate_staged.cpp
                                validate_box_moves.cpp)
target_link_libraries(memtube_validate PRIVATE memtube_core memtube_analysis GTest::gtest)
memtube_kokkos_target(memtube_validate)
add_test(NAME validate.membrane COMMAND memtube_validate)
set_tests_properties(validate.membrane PROPERTIES LABELS validate TIMEOUT 7200 ENVIRONMENT "OMP_PROC_BIND=false")

# The command line end to end: exit codes, messages, signals, kill -9 and resume (tests/cli).
add_test(NAME cli.commands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:memtube> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.commands PROPERTIES LABELS unit TIMEOUT 600 ENVIRONMENT "OMP_PROC_BIND=false")

# Layout (issue 26): no function in host/ over 120 lines; the checker first on a sample with a
# known answer (a long function with a lambda and blocks inside, short ones around it).
add_test(NAME style.function_length_checker COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/style/function_length.py --self-test)
add_test(NAME style.function_length
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/style/function_length.py --limit 120 ${PROJECT_SOURCE_DIR}/host)
set_tests_properties(style.function_length_checker style.function_length PROPERTIES LABELS unit TIMEOUT 60)

# The stored references (tests/data: MBAR free energies, statistical inefficiency and equilibration
# detection, checked by test_mbar.cpp and test_autocorrelation.cpp) are what pymbar (Debian
# python3-pymbar, a test dependency only) computes from the stored data.
add_test(NAME pymbar.references
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/data/make_pymbar_references.py --check
                 ${CMAKE_CURRENT_SOURCE_DIR}/data)
set_tests_properties(pymbar.references PROPERTIES LABELS unit TIMEOUT 120)

# Damaged results files (tests/fuzz): every dataset deleted or reshaped, flipped bytes,
# truncations; info, analyze and resume answer exit 2 with one line or the undamaged result.
add_test(NAME fuzz.results_files
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_results.py $<TARGET_FILE:memtube>
                 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
set_tests_properties(fuzz.results_files PROPERTIES LABELS long TIMEOUT 300)
# Impossible stored values (tests/fuzz/fuzz_values.py): one value of every dataset of a plain and
# a staged file made NaN, inf, negative, 2^31-1, 2^63-1, 1e300, or the dataset retyped or reshaped
# (valid HDF5 checksums), through info, analyze, --resume and --extend (about 1,200 files, 90 s).
add_test(NAME fuzz.stored_values
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_values.py $<TARGET_FILE:memtube>
                 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_values_work)
set_tests_properties(fuzz.stored_values PROPERTIES LABELS long TIMEOUT 900 RUN_SERIAL TRUE)

# kill -9 at 20 random moments, each followed by --resume: the finished file is bitwise the file
# of an uninterrupted run (tests/cli/kill_resume.py).
add_test(NAME cli.kill_resume
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_resume.py $<TARGET_FILE:memtube>
                 ${CMAKE_CURRENT_BINARY_DIR}/kill_resume_work)
set_tests_properties(cli.kill_resume PROPERTIES LABELS long TIMEOUT 300)

# SIGINT, SIGTERM and SIGUSR1 at 0-40 ms after start: always held for memtube's handler, the run
# checkpoints and exits 3 (tests/cli/early_signals.py; about 5 s).
add_test(NAME cli.early_signals
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/early_signals.py $<TARGET_FILE:memtube>
                 ${CMAKE_CURRENT_BINARY_DIR}/early_signals_work)
set_tests_properties(cli.early_signals PROPERTIES LABELS unit TIMEOUT 300)

# Runs started together on r.h5 and r.hdf5 (shared sidecars): exactly one runs (about 20 s).
add_test(NAME cli.shared_stem_race
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/shared_stem_race.py $<TARGET_FILE:memtube>
                 ${CMAKE_CURRENT_BINARY_DIR}/shared_stem_race_work)
set_tests_properties(cli.shared_stem_race PROPERTIES LABELS long TIMEOUT 300)

# A reader polling runs while they checkpoint and consolidate: never "damaged" (label long: about
# a minute of repeated short runs).
add_test(NAME cli.reader_race COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reader_race.sh $<TARGET_FILE:memtube>)
set_tests_properties(cli.reader_race PROPERTIES LABELS long TIMEOUT 400 RUN_SERIAL TRUE)

# memtube run under mpirun -n 2 (oversubscribed on 2 cores): 1 and 2 ranks give the same results,
# kill -9 and SIGTERM with resumes across rank counts, a config error (tests/cli/mpi_runs.py), and
# a failure on one rank stopping both (tests/test_mpi_run.cpp).
if(MEMTUBE_HAS_MPI AND MPIEXEC_EXECUTABLE)
  set(memtube_mpi_env "OMP_PROC_BIND=false;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_test(NAME mpi.runs
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_runs.py $<TARGET_FILE:memtube>
                   ${MPIEXEC_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/mpi_runs_work)
  set_tests_properties(mpi.runs PROPERTIES LABELS long TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "${memtube_mpi_env}")
  add_executable(memtube_mpi_tests test_mpi_run.cpp)
  target_link_libraries(memtube_mpi_tests PRIVATE memtube_core memtube_mpi GTest::gtest)
  target_compile_definitions(memtube_mpi_tests PRIVATE MEMTUBE_MPI_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/mpi_tests_work")
  memtube_kokkos_target(memtube_mpi_tests)
  add_test(NAME mpi.failures COMMAND ${MPIEXEC_EXECUTABLE} -n 2 $<TARGET_FILE:memtube_mpi_tests>)
  set_tests_properties(mpi.failures PROPERTIES LABELS unit TIMEOUT 120 RUN_SERIAL TRUE ENVIRONMENT "${memtube_mpi_env}")
endif()

# The Python reader (python/, docs/python.md) against memtube itself, run with the package that
# scripts/setup.sh installed into build/python-env (pytest from Debian).
add_test(NAME python.reader
         COMMAND ${PROJECT_SOURCE_DIR}/build/python-env/bin/python -m pytest -q -p no:cacheprovider
                 ${PROJECT_SOURCE_DIR}/python/tests --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python_reader_work)
set_tests_properties(python.reader PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "MEMTUBE=$<TARGET_FILE:memtube>;OMP_PROC_BIND=false")

# The install rules and the exported package: install into a temporary prefix and build a
# downstream project with find_package(memtube) (tests/install).
add_test(NAME install.package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${Kokkos_DIR})
set_tests_properties(install.package PROPERTIES LABELS unit TIMEOUT 300)
