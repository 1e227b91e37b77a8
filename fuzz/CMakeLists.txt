# libFuzzer targets, one per reader of user files (README, "Quality gates").
# Each *_fuzz.cpp defines LLVMFuzzerTestOneInput; its seed corpus is
# corpus/<name without _fuzz>/. Built with EGM_FUZZ=ON (clang), normally
# together with EGM_SANITIZE=address,undefined. scripts/quality.sh fuzzes each
# for a bounded time; ctest only replays the seed corpus (label "fuzz"), so a
# crash input added to a corpus stays a regression test.
file(GLOB EGM_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${EGM_FUZZERS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" corpus ${name})
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE egm_optimizer)
  target_compile_definitions(${name} PRIVATE EGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  egm_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  if(EGM_BUILD_TESTS)
    add_test(NAME ${name}.corpus
             COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
    set_tests_properties(${name}.corpus PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
endforeach()
