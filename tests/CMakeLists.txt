# One executable per *_test.cpp, registered with ctest through egm_add_test:
# unit/ (one piece on its own), verification/ (against closed forms and
# published results), scenario/ (whole evaluations of the machines), cli/
# (the egmopt command as a user runs it).
include(GoogleTest)
# Executables whose tests take minutes under ASan + UBSan, labelled
# "sanitizer_slow", which scripts/quality.sh leaves out (the Release suite
# runs them): optimize_cli_test (whole studies through the command line),
# tehd_test (the whole TEHD model at the default FE resolution) and
# evaluate_switches_test (evaluate's switches through the command line).
# Their code paths run under the sanitizers on coarse settings:
# tehd_coarse_test, study_resume_test, evaluate_cli_test.
set(EGM_SANITIZER_SLOW_TESTS optimize_cli_test tehd_test evaluate_switches_test)
# Executables of the "slow" label: refined evaluations that hold the
# validation rows of docs/validation.md (minutes in Release). The default run
# leaves them out (ctest -LE '^slow$'); CI runs them after it
# (scripts/test.sh slow), the sanitizer run never.
set(EGM_SLOW_TESTS convergence_test)
function(egm_add_test src)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE egm_optimizer PNG::PNG GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  egm_warnings(${name})
  add_dependencies(${name} egmopt)  # CLI end-to-end tests run the binary
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # test_support.hpp
  target_compile_definitions(${name} PRIVATE
    EGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EGM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(name IN_LIST EGM_SLOW_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1200 LABELS slow)
  elseif(name IN_LIST EGM_SANITIZER_SLOW_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS sanitizer_slow)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()
file(GLOB EGM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cpp)
foreach(t ${EGM_TESTS})
  egm_add_test(${t})
endforeach()
