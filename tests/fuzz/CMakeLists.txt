# libFuzzer targets, one per reader (DUSTDEM_FUZZ=ON, clang only). They link a library of the
# readers alone (io, model, state, aggregate, the time-series table, the run configuration),
# instrumented for coverage with ASan and UBSan; the engine is not needed.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DUSTDEM_FUZZ needs clang (CC=clang-14 CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
endif()
set(DUSTDEM_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
file(GLOB DUSTDEM_READER_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/io/*.cpp ${PROJECT_SOURCE_DIR}/src/model/*.cpp ${PROJECT_SOURCE_DIR}/src/state/*.cpp
     ${PROJECT_SOURCE_DIR}/src/aggregate/*.cpp ${PROJECT_SOURCE_DIR}/src/analysis/timeseries_table.cpp
     ${PROJECT_SOURCE_DIR}/src/analysis/force_statistics.cpp ${PROJECT_SOURCE_DIR}/src/run/run_config.cpp)
add_library(dustdem_readers_fuzz STATIC ${DUSTDEM_READER_SOURCES})
target_include_directories(dustdem_readers_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(dustdem_readers_fuzz PUBLIC dustdem_kernels dustdem_deps dustdem_flags)
target_compile_options(dustdem_readers_fuzz PUBLIC ${DUSTDEM_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(dustdem_readers_fuzz PUBLIC -fsanitize=address,undefined)
foreach(target aggregate checkpoint snapshot timeseries_csv config)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dustdem_readers_fuzz)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
