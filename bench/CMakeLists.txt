# Benchmarks measure and print; they never assert. Not part of ctest.
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE dustdem_core)
