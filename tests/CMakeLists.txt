# One doctest executable per area; each is one ctest entry.
add_library(dustdem_test_main OBJECT test_main.cpp)
target_link_libraries(dustdem_test_main PUBLIC doctest::doctest dustdem_core)

function(dustdem_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dustdem_test_main doctest::doctest dustdem_core)
  target_compile_definitions(${name} PRIVATE DUSTDEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             DUSTDEM_BINARY="$<TARGET_FILE:dustdem>"
                                             DUSTDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
endfunction()


dustdem_test(test_material test_material.cpp)
dustdem_test(test_jkr test_jkr.cpp)
dustdem_test(test_tangential test_tangential.cpp)
dustdem_test(test_simd_kernel test_simd_kernel.cpp)
dustdem_test(test_neighbour_search test_neighbour_search.cpp)
dustdem_test(test_gather_index test_gather_index.cpp)
dustdem_test(test_array_placement test_array_placement.cpp)
dustdem_test(test_decomposition test_decomposition.cpp)
dustdem_test(test_aggregate test_aggregate.cpp)
dustdem_test(test_cli test_cli.cpp)
add_dependencies(test_cli dustdem)
dustdem_test(test_engine_physics test_engine_physics.cpp)
dustdem_test(test_engine_box test_engine_box.cpp)
dustdem_test(test_production test_production.cpp)
dustdem_test(test_compression_physics test_compression_physics.cpp)
dustdem_test(test_analysis test_analysis.cpp)
dustdem_test(test_records test_records.cpp)
dustdem_test(test_fabric test_fabric.cpp)
dustdem_test(test_xdmf test_xdmf.cpp)
add_dependencies(test_xdmf dustdem)

# A shell test of a tool on real tiny runs: bash tests/NAME.sh DUSTDEM TOOL SCRATCH, the scratch
# folder test_scratch/<NAME without test_>.
function(dustdem_tool_test name tool)
  string(REGEX REPLACE "^test_" "" scratch ${name})
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${name}.sh $<TARGET_FILE:dustdem> ${PROJECT_SOURCE_DIR}/${tool}
                   ${CMAKE_BINARY_DIR}/test_scratch/${scratch})
endfunction()

# tools/figures.py on a tiny run (needs /usr/bin/python3 with matplotlib and h5py: tools/setup.sh).
dustdem_tool_test(test_figures tools/figures.py)
# tools/figures.py on damaged copies of a tiny run: one line and exit 1 each, no traceback.
dustdem_tool_test(test_figures_bad_input tools/figures.py)

# tools/ensemble_pool.py on synthetic ensembles with known mean and scatter, and on bad input
# (issue 13, item 4; needs /usr/bin/python3 with numpy and matplotlib).
add_test(NAME test_ensemble_pool
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_ensemble_pool.sh ${PROJECT_SOURCE_DIR}/tools/ensemble_pool.py
                 ${CMAKE_BINARY_DIR}/test_scratch/ensemble_pool)
# tools/ensemble_compare.py: per-seed ratios of settings, intervals and verdicts, and bad input
add_test(NAME test_ensemble_compare
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_ensemble_compare.sh ${PROJECT_SOURCE_DIR}/tools/ensemble_compare.py
                 ${CMAKE_BINARY_DIR}/test_scratch/ensemble_compare)
# tools/ensemble.sh end to end on 2 seeds of a 2^6 aggregate: step limit, resume, keep, signal.
dustdem_tool_test(test_ensemble tools/ensemble.sh)

# tools/carry_run.sh: a run carried to a fresh folder (as to a fresh machine) resumes bit for bit,
# also when saved while dustdem writes; bad use refused.
dustdem_tool_test(test_carry_run tools/carry_run.sh)

# tools/paper_runs.sh on a tiny stand-in: run, finish, carry, restore on a "fresh machine", refuse a stale copy.
dustdem_tool_test(test_paper_runs tools/paper_runs.sh)

# run.xdmf read by ParaView (pvbatch) on a tiny run; skipped (exit 77) without paraview,
# python3-paraview and h5py.
add_test(NAME test_paraview
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_paraview.sh $<TARGET_FILE:dustdem> ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.py
                 ${CMAKE_BINARY_DIR}/test_scratch/paraview)
set_tests_properties(test_paraview PROPERTIES SKIP_RETURN_CODE 77)

# Run-directory lock, status and strict options: real dustdem processes (issues 14, 15).
dustdem_test(test_run_dir_lock test_run_dir_lock.cpp)
add_dependencies(test_run_dir_lock dustdem)
dustdem_test(test_run_status test_run_status.cpp test_run_history.cpp)
add_dependencies(test_run_status dustdem)
dustdem_test(test_strict_options test_strict_options.cpp)
add_dependencies(test_strict_options dustdem)

# Every MODEL §n cited in the code and docs exists in docs/MODEL.md; nothing refers outside the project.
add_test(NAME test_citations COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_citations.sh ${PROJECT_SOURCE_DIR})
dustdem_test(test_readers test_readers.cpp)
add_dependencies(test_readers dustdem)
# A full disk (a tiny tmpfs, so root only; skipped otherwise) during compress and resume.
add_test(NAME test_disk_full
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_disk_full.sh $<TARGET_FILE:dustdem> ${CMAKE_BINARY_DIR}/test_scratch/disk_full)
set_tests_properties(test_disk_full PROPERTIES SKIP_RETURN_CODE 77)
# Every kept fuzz crasher and seed through its reader, in the normal build (tests/fuzz/README.md).
dustdem_test(test_fuzz_regressions test_fuzz_regressions.cpp)
target_compile_definitions(test_fuzz_regressions PRIVATE DUSTDEM_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")

# Under DUSTDEM_SANITIZE: HDF5 (not instrumented) mallocs sizes read from corrupt files and
# handles NULL as an error, as glibc gives it; ASan would abort instead. HDF5 1.10.8's own leak
# on a failed H5Fopen is suppressed (tests/fuzz/README.md). dustdem's operator new is still checked.
if(DUSTDEM_SANITIZE)
  get_property(dustdem_all_tests DIRECTORY PROPERTY TESTS)
  set_tests_properties(${dustdem_all_tests} PROPERTIES ENVIRONMENT
                       "ASAN_OPTIONS=allocator_may_return_null=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lsan.supp")
endif()

# The domain decomposition on R = 1 … 4 ranks (oversubscribed: this machine has 2 cores).
if(MPI_CXX_FOUND AND DUSTDEM_MPI)
  add_executable(test_mpi_decomposition mpi/test_mpi_decomposition.cpp)
  target_link_libraries(test_mpi_decomposition PRIVATE dustdem_core)
  foreach(ranks 1 2 3 4)
    add_test(NAME test_mpi_decomposition_np${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:test_mpi_decomposition> 20000)
    set_tests_properties(test_mpi_decomposition_np${ranks} PROPERTIES
      RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
  # Threads inside ranks: 2 ranks x 2 threads, the same bits.
  add_test(NAME test_mpi_decomposition_np2_threads2
           COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:test_mpi_decomposition> 20000)
  set_tests_properties(test_mpi_decomposition_np2_threads2 PROPERTIES
    RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=2;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  # Every transfer in pieces of at most 4 KiB (rounds of gathers, chunked point-to-point
  # messages and broadcasts): the path a 2^24-particle checkpoint takes past MPI's int counts.
  add_test(NAME test_mpi_decomposition_np3_small_messages
           COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 3 $<TARGET_FILE:test_mpi_decomposition> 20000)
  set_tests_properties(test_mpi_decomposition_np3_small_messages PROPERTIES
    RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1;DUSTDEM_MPI_MESSAGE_BYTES=4096;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_test(NAME test_mpi_fault COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_mpi_fault.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dustdem>)
  set_tests_properties(test_mpi_fault PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  add_test(NAME test_mpi_runs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_mpi_runs.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:dustdem>)
  set_tests_properties(test_mpi_runs PROPERTIES RUN_SERIAL TRUE TIMEOUT 900)
else()
  add_test(NAME test_mpi_decomposition COMMAND ${CMAKE_COMMAND} -E echo "skipped: dustdem was built without MPI (Debian: libopenmpi-dev)")
  set_tests_properties(test_mpi_decomposition PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()
