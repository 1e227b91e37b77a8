# Quality gates (README, "Quality gates"): warnings for our own targets,
# sanitizers for everything we compile, libFuzzer targets.
#
#   EGM_WERROR=ON            warnings in egmopt's own code are errors (CI)
#   EGM_SANITIZE=address,undefined
#                            compile and link every target with these sanitizers;
#                            UBSan findings abort (-fno-sanitize-recover=all)
#   EGM_FUZZ=ON              build the libFuzzer targets in fuzz/ (clang only);
#                            the libraries get coverage instrumentation
#
# Third-party headers (Eigen, SuiteSparse, toml++, Boost, ...) come in through
# imported targets or SYSTEM include directories, so their warnings never count.

option(EGM_WERROR "Treat warnings in egmopt's own code as errors" OFF)
set(EGM_SANITIZE "" CACHE STRING "Sanitizers for all targets, comma-separated (e.g. address,undefined); empty = none")
option(EGM_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

# Warnings that pay off in numerical code: shadowed names (an inner `b` hiding
# the right-hand side of an assembly loop), classes deleted through a base
# without a virtual destructor, hidden overloads, silent fall-through, format
# strings, casts dropping const, non-static free functions without a
# declaration (dead or misplaced code); with GCC also duplicated conditions
# and branches and suspicious logical operators. -Wconversion and
# -Wdouble-promotion are left out: thousands of int<->size_t / double
# findings in index arithmetic, few of them bugs.
set(EGM_WARNING_FLAGS
  -Wall -Wextra -Wpedantic
  -Wshadow
  -Wnon-virtual-dtor -Woverloaded-virtual
  -Wimplicit-fallthrough
  -Wformat=2
  -Wcast-qual
  -Wmissing-declarations)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND EGM_WARNING_FLAGS -Wduplicated-cond -Wduplicated-branches -Wlogical-op
    # GCC 12 false positive in libstdc++'s inlined std::string operator+ at -O3
    # (GCC bugs 105329, 105651): reported against our call sites, not fixable there.
    -Wno-restrict)
endif()
if(EGM_WERROR)
  list(APPEND EGM_WARNING_FLAGS -Werror)
endif()

# egm_warnings(target ...): our warning set on our own targets (PRIVATE, so it
# never leaks to whoever links them).
function(egm_warnings)
  foreach(t ${ARGN})
    target_compile_options(${t} PRIVATE ${EGM_WARNING_FLAGS})
  endforeach()
endfunction()

if(EGM_SANITIZE)
  # -O1 keeps the sanitized suite fast enough; frame pointers give readable
  # stacks; every UBSan finding aborts so a finding fails the test.
  add_compile_options(-fsanitize=${EGM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${EGM_SANITIZE})
  message(STATUS "egmopt: sanitizers ${EGM_SANITIZE}")
endif()

if(EGM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EGM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(apt-get install clang)")
  endif()
endif()
