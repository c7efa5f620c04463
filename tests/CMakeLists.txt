# One doctest executable per area; each is one ctest entry.
add_library(dustdem_test_main OBJECT test_main.cpp)
target_link_libraries(dustdem_test_main PUBLIC doctest::doctest dustdem_core)

function(dustdem_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dustdem_test_main doctest::doctest dustdem_core)
  target_compile_definitions(${name} PRIVATE DUSTDEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             DUSTDEM_BINARY="$<TARGET_FILE:dustdem>")
  add_test(NAME ${name} COMMAND ${name})
endfunction()


dustdem_test(test_material test_material.cpp)
dustdem_test(test_jkr test_jkr.cpp)
dustdem_test(test_tangential test_tangential.cpp)
dustdem_test(test_aggregate test_aggregate.cpp)
dustdem_test(test_cli test_cli.cpp)
add_dependencies(test_cli dustdem)
dustdem_test(test_engine_physics test_engine_physics.cpp)
dustdem_test(test_engine_box test_engine_box.cpp)
dustdem_test(test_production test_production.cpp)
dustdem_test(test_compression_physics test_compression_physics.cpp)
dustdem_test(test_analysis test_analysis.cpp)

# tools/figures.py on a tiny run (needs /usr/bin/python3 with matplotlib and h5py: tools/setup.sh).
add_test(NAME test_figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.sh $<TARGET_FILE:dustdem> ${PROJECT_SOURCE_DIR}/tools/figures.py
                 ${CMAKE_BINARY_DIR}/test_scratch/figures)

# Run-directory lock, status and strict options: real dustdem processes (issues 14, 15).
dustdem_test(test_run_dir_lock test_run_dir_lock.cpp)
add_dependencies(test_run_dir_lock dustdem)
dustdem_test(test_run_status test_run_status.cpp)
add_dependencies(test_run_status dustdem)
dustdem_test(test_strict_options test_strict_options.cpp)
add_dependencies(test_strict_options dustdem)
