# Benchmarks: built with the project, never run by ctest.
file(GLOB EGM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(b ${EGM_BENCHES})
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b})
  egm_warnings(${name})
  target_link_libraries(${name} PRIVATE egm_optimizer benchmark::benchmark TBB::tbb)
  target_compile_definitions(${name} PRIVATE EGM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
