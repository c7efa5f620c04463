# Compiler flags shared by every dustdem target.
add_library(dustdem_flags INTERFACE)
target_compile_options(dustdem_flags INTERFACE -Wall -Wextra -Wshadow)
if(DUSTDEM_WERROR)
  target_compile_options(dustdem_flags INTERFACE -Werror)
endif()
# The target CPU: this machine's (NATIVE=ON), or DUSTDEM_ARCH (e.g. x86-64-v3 for AVX2
# machines), or the compiler's portable default. It sets the contact kernel's vector width.
set(DUSTDEM_ARCH "" CACHE STRING "-march value when DUSTDEM_NATIVE is OFF (empty: the compiler's default)")
if(DUSTDEM_NATIVE)
  target_compile_options(dustdem_flags INTERFACE -march=native)
elseif(DUSTDEM_ARCH)
  target_compile_options(dustdem_flags INTERFACE -march=${DUSTDEM_ARCH})
endif()
# -O3 for Release (CMake's default Release is -O3 -DNDEBUG for GCC; state it explicitly).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
# No -ffast-math: the physics needs IEEE semantics for bitwise-reproducible runs.
# -fno-math-errno only drops the errno side effect of sqrt, so sqrt loops can vectorize;
# results are unchanged.
target_compile_options(dustdem_flags INTERFACE -fno-math-errno)
# ASan + UBSan for the whole build (a build-asan/ tree for the test suite). Stops at the first
# UBSan report too, so ctest sees it.
if(DUSTDEM_SANITIZE)
  target_compile_options(dustdem_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(dustdem_flags INTERFACE -fsanitize=address,undefined)
endif()
