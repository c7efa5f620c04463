# Every dependency comes from a Debian package; a missing one stops configuration
# with the name of the package that provides it (tools/setup.sh installs them all).
macro(dustdem_require found_var what debian_package)
  if(NOT ${found_var})
    message(FATAL_ERROR "dustdem: ${what} not found. Install the Debian package '${debian_package}' "
                        "(as root: apt-get install ${debian_package}, or run tools/setup.sh).")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
dustdem_require(Eigen3_FOUND "Eigen3" libeigen3-dev)

find_package(OpenMP QUIET COMPONENTS CXX)
dustdem_require(OpenMP_CXX_FOUND "OpenMP for C++" "g++ (libgomp1)")

find_package(HDF5 QUIET COMPONENTS C)
dustdem_require(HDF5_FOUND "HDF5 C library" libhdf5-dev)

find_package(CLI11 QUIET CONFIG)
dustdem_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(spdlog QUIET CONFIG)
dustdem_require(spdlog_FOUND "spdlog" libspdlog-dev)

find_package(doctest QUIET CONFIG)
dustdem_require(doctest_FOUND "doctest" doctest-dev)

add_library(dustdem_deps INTERFACE)
target_link_libraries(dustdem_deps INTERFACE Eigen3::Eigen OpenMP::OpenMP_CXX CLI11::CLI11 spdlog::spdlog)
target_include_directories(dustdem_deps SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(dustdem_deps INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(dustdem_deps INTERFACE ${HDF5_DEFINITIONS})

# MPI (Debian's Open MPI: openmpi-bin, libopenmpi-dev) for the domain decomposition of
# src/parallel. Optional: without it the same sources build a one-rank binary.
option(DUSTDEM_MPI "Build with MPI (the domain decomposition of src/parallel)" ON)
if(DUSTDEM_MPI)
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(dustdem_deps INTERFACE MPI::MPI_CXX)
    target_compile_definitions(dustdem_deps INTERFACE DUSTDEM_HAVE_MPI=1)
    message(STATUS "dustdem: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}): mpirun -np R dustdem … decomposes the box")
  else()
    message(STATUS "dustdem: MPI not found (Debian: libopenmpi-dev): a one-rank build")
  endif()
endif()
