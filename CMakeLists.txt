cmake_minimum_required(VERSION 3.20)
project(dustdem VERSION 0.6.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DUSTDEM_NATIVE "Compile for this machine's CPU (-march=native)" ON)
option(DUSTDEM_WERROR "Treat warnings as errors (CI)" OFF)
option(DUSTDEM_SANITIZE "Build everything with AddressSanitizer and UBSan (-fsanitize=address,undefined)" OFF)
option(DUSTDEM_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DustdemDependencies)
include(DustdemFlags)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/dustdem_version.hpp @ONLY)

# Header-only contact physics (PHYSICS §2-§4).
add_library(dustdem_kernels INTERFACE)
target_include_directories(dustdem_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/kernels)

file(GLOB_RECURSE DUSTDEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dustdem_core STATIC ${DUSTDEM_SOURCES})
target_include_directories(dustdem_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(dustdem_core PUBLIC dustdem_kernels dustdem_deps dustdem_flags)

add_executable(dustdem tools/dustdem.cpp)
target_link_libraries(dustdem PRIVATE dustdem_core)

add_subdirectory(bench)

if(DUSTDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
