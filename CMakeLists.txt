cmake_minimum_required(VERSION 3.22)
project(memtube VERSION 0.1.0 DESCRIPTION "Monte Carlo sampler for protein-remodelled membranes" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
option(MEMTUBE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MEMTUBE_BUILD_BENCH "Build memtube_bench (Google Benchmark)" ON)
option(MEMTUBE_ENABLE_MPI "Build memtube run across MPI ranks when MPI is found" ON)
set(MEMTUBE_SANITIZE "" CACHE STRING "Sanitizers for a debug build, e.g. address,undefined")

find_package(Kokkos 5.0 REQUIRED)
message(STATUS "memtube: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR}, devices: ${Kokkos_DEVICES}")

if(MEMTUBE_SANITIZE)
  add_compile_options(-fsanitize=${MEMTUBE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MEMTUBE_SANITIZE})
endif()

# Kokkos-bearing targets compile (and link) through nvcc_wrapper on CUDA builds; pure-C++ host
# code (config, I/O, analysis, CLI) always builds with the host compiler.
function(memtube_kokkos_target target)
  if(Kokkos_ENABLE_CUDA)
    kokkos_compilation(TARGET ${target})
  endif()
endfunction()

set(MEMTUBE_WARNINGS -Wall -Wextra)

# Pure C++ host library: meshes, lattice, topology validation, spectra (no Kokkos headers; FFTW).
add_library(memtube_host STATIC
  host/mesh.cpp
  host/lattice.cpp
  host/closed_meshes.cpp
  host/topology_validator.cpp
  host/run_communicator.cpp
  host/analysis/autocorrelation.cpp
  host/analysis/nonuniform_fft.cpp
  host/analysis/undulation_spectrum.cpp
  host/analysis/widom.cpp)
target_include_directories(memtube_host PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(memtube_host PRIVATE ${MEMTUBE_WARNINGS})
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
target_link_libraries(memtube_host PRIVATE PkgConfig::FFTW3)

# Pure C++ configs and files: TOML run configs (toml++), HDF5 results and snapshots, XDMF.
find_package(tomlplusplus CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
# The results-file layout both readers check (python/memtube/results_layout.toml), compiled in.
set(MEMTUBE_LAYOUT_FILE ${PROJECT_SOURCE_DIR}/python/memtube/results_layout.toml)
file(READ ${MEMTUBE_LAYOUT_FILE} MEMTUBE_RESULTS_LAYOUT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MEMTUBE_LAYOUT_FILE})
configure_file(host/io/results_layout_text.cpp.in ${PROJECT_BINARY_DIR}/generated/results_layout_text.cpp @ONLY)
add_library(memtube_io STATIC
  host/config/run_config.cpp
  host/config/replica_table.cpp
  host/io/record_consistency.cpp
  host/io/results_layout.cpp
  ${PROJECT_BINARY_DIR}/generated/results_layout_text.cpp
  host/io/hdf5_io.cpp
  host/io/atomic_file.cpp
  host/io/record_partition.cpp
  host/io/results_file.cpp
  host/io/results_widom.cpp
  host/io/results_spectrum.cpp
  host/io/results_series.cpp
  host/io/results_staged.cpp
  host/io/results_history.cpp
  host/io/results_replicas.cpp
  host/io/results_chain.cpp
  host/io/results_summary.cpp
  host/io/series_observables.cpp
  host/io/snapshot_file.cpp)
target_include_directories(memtube_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(memtube_io PUBLIC memtube_host PRIVATE tomlplusplus::tomlplusplus ${HDF5_HL_LIBRARIES}
                      ${HDF5_C_LIBRARIES})
target_compile_options(memtube_io PRIVATE ${MEMTUBE_WARNINGS})

# Pure C++ analysis of results files (Eigen, FFTW): memtube analyze.
find_package(Eigen3 3.4 CONFIG REQUIRED)
# One file per table of `memtube analyze` (docs/architecture.md, "Adding a measurement").
file(GLOB MEMTUBE_ANALYSIS_TABLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host/analysis/tables/*.cpp)
add_library(memtube_analysis STATIC
  host/analysis/analyze.cpp
  host/analysis/analysis_point.cpp
  host/analysis/point_estimates.cpp
  host/analysis/tube_census.cpp
  ${MEMTUBE_ANALYSIS_TABLES}
  host/analysis/bar.cpp
  host/analysis/harmonic_insertion.cpp
  host/analysis/curvature_modes.cpp
  host/analysis/mbar.cpp
  host/analysis/replica_estimate.cpp
  host/analysis/spectrum_fit.cpp
  host/analysis/staged_estimate.cpp
  host/analysis/estimate_agreement.cpp
  host/analysis/ladder_spacing.cpp
  host/analysis/replica_flow.cpp
  host/analysis/window_autocorrelation.cpp
  host/analysis/staged_results.cpp
  host/analysis/convergence_advice.cpp
  host/analysis/test_area_tension.cpp
  host/analysis/thermodynamic_integration.cpp
  host/analysis/transition_analysis.cpp
  host/analysis/tubule_analysis.cpp)
target_include_directories(memtube_analysis PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(memtube_analysis PUBLIC memtube_io Eigen3::Eigen PRIVATE PkgConfig::FFTW3)
target_include_directories(memtube_analysis PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(memtube_analysis PRIVATE ${MEMTUBE_WARNINGS})

# Kokkos library: replica batches, kernels and the host algorithms that launch them.
add_library(memtube_core STATIC
  host/replica_batch.cpp
  host/geometry.cpp
  host/runtime.cpp
  host/sampler.cpp
  host/widom_insertion.cpp
  host/staged_insertion.cpp
  host/window_exchange.cpp
  host/run/rank_group.cpp
  host/run/run_log.cpp
  host/run/run_setup.cpp
  host/run/continuation.cpp
  host/run/run_files.cpp
  host/run/step_context.cpp
  host/run/checkpoint.cpp
  host/run/operations.cpp
  host/run/operations/step_tuner.cpp
  host/run/operations/series_recorder.cpp
  host/run/operations/curvature_histogram.cpp
  host/run/operations/undulation_spectrum.cpp
  host/run/operations/text_log_writer.cpp
  host/run/operations/widom_insertions.cpp
  host/run/operations/window_exchange.cpp
  host/run/operations/staged_samples.cpp
  host/run/operations/ladder_pilot.cpp
  host/run/operations/snapshot_writer.cpp
  host/run/operations/checkpointer.cpp
  host/run_driver.cpp)
target_include_directories(memtube_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(memtube_core PUBLIC memtube_io memtube_analysis Kokkos::kokkos)
target_compile_definitions(memtube_core PRIVATE MEMTUBE_VERSION="${PROJECT_VERSION}")
memtube_kokkos_target(memtube_core)

# MPI for `memtube run` across ranks (docs/mpi.md): ON when MPI is found; without it the same
# session class refuses a launch with several ranks.
if(MEMTUBE_ENABLE_MPI)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  add_library(memtube_mpi STATIC host/mpi/launcher.cpp host/mpi/mpi_session.cpp)
  target_link_libraries(memtube_mpi PUBLIC memtube_host PRIVATE MPI::MPI_C)
  # The C API only (Open MPI and MPICH would otherwise pull in their deprecated C++ bindings).
  target_compile_definitions(memtube_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  message(STATUS "memtube: MPI ${MPI_C_VERSION} (memtube run across ranks)")
else()
  add_library(memtube_mpi STATIC host/mpi/launcher.cpp host/mpi/mpi_session_none.cpp)
  target_link_libraries(memtube_mpi PUBLIC memtube_host)
  message(STATUS "memtube: without MPI")
endif()
target_compile_options(memtube_mpi PRIVATE ${MEMTUBE_WARNINGS})
set(MEMTUBE_HAS_MPI ${MPI_C_FOUND})

# Command line: pure C++, reaches Kokkos only through memtube/runtime.hpp.
find_package(CLI11 CONFIG REQUIRED)
add_library(memtube_cli STATIC host/cli/cli.cpp host/cli/output_guard.cpp host/cli/output_sidecars.cpp)
target_include_directories(memtube_cli PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(memtube_cli PUBLIC memtube_analysis PRIVATE memtube_core memtube_mpi CLI11::CLI11)
target_compile_definitions(memtube_cli PRIVATE MEMTUBE_VERSION="${PROJECT_VERSION}")
target_compile_options(memtube_cli PRIVATE ${MEMTUBE_WARNINGS})

add_executable(memtube_program host/cli/main.cpp)
target_link_libraries(memtube_program PRIVATE memtube_cli)
memtube_kokkos_target(memtube_program)

# The `memtube` command itself: a launcher without libc whose first system call blocks the stop
# signals, so none is lost to its default action before memtube_program's handlers are installed
# (host/cli/launcher.c).
add_executable(memtube host/cli/launcher.c)
target_compile_options(memtube PRIVATE -ffreestanding -fno-builtin -fno-stack-protector -fno-pie
                                       -fno-tree-loop-distribute-patterns -fno-asynchronous-unwind-tables)
target_link_options(memtube PRIVATE -static -nostdlib -no-pie)
set_target_properties(memtube PROPERTIES POSITION_INDEPENDENT_CODE OFF)
add_dependencies(memtube memtube_program)

# Install: the memtube executable, the libraries and public headers, and an exported CMake package
# (find_package(memtube) gives memtube::memtube_host, _io, _analysis, _core and memtube::memtube).
include(CMakePackageConfigHelpers)
install(TARGETS memtube memtube_host memtube_io memtube_analysis memtube_core
        EXPORT memtubeTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS memtube_program RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/memtube)
install(DIRECTORY include/memtube DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT memtubeTargets NAMESPACE memtube:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/memtube)
configure_package_config_file(cmake/memtubeConfig.cmake.in ${PROJECT_BINARY_DIR}/memtubeConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/memtube)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/memtubeConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/memtubeConfig.cmake ${PROJECT_BINARY_DIR}/memtubeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/memtube)
install(FILES LICENSE CITATION.cff README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/memtube)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/memtube/docs)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/memtube/configs)

if(MEMTUBE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(memtube_bench bench/bench_main.cpp bench/bench_geometry.cpp bench/bench_sweep.cpp
                             bench/bench_widom.cpp bench/bench_checkpoint.cpp bench/bench_mbar.cpp
                             bench/bench_box_moves.cpp bench/bench_bump_moves.cpp)
  target_link_libraries(memtube_bench PRIVATE memtube_core memtube_analysis benchmark::benchmark)
  memtube_kokkos_target(memtube_bench)
endif()

if(MEMTUBE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
