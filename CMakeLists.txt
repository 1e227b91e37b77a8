cmake_minimum_required(VERSION 3.22)
project(egmopt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EGM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(EGM_BUILD_BENCH "Build the Google Benchmark programs" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EgmDependencies)   # every find_package, each naming its Debian package
include(EgmQuality)        # warnings, EGM_WERROR, EGM_SANITIZE, EGM_FUZZ

add_subdirectory(solver)    # egm_solver: the physics
add_subdirectory(input)     # egm_input: design files and their tables
add_subdirectory(report)    # egm_report: outputs and pictures
add_subdirectory(optimizer) # egm_optimizer and the egmopt command line
if(EGM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EGM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(EGM_FUZZ)
  # Coverage feedback for the fuzzer from the readers and everything they call.
  foreach(lib egm_solver egm_input egm_optimizer)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  add_subdirectory(fuzz)
endif()
