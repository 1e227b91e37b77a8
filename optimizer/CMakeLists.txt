# egm_optimizer: design space, objectives, algorithms, studies, and the verbs
# the command line calls. Depends on egm_solver, egm_input, egm_report.
file(GLOB_RECURSE EGM_OPTIMIZER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(egm_optimizer STATIC ${EGM_OPTIMIZER_SOURCES})
target_include_directories(egm_optimizer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(egm_optimizer PUBLIC egm_solver egm_input egm_report
  PRIVATE TBB::tbb NLopt::nlopt PkgConfig::IPOPT tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
egm_warnings(egm_optimizer)

add_executable(egmopt app/main.cpp)
target_link_libraries(egmopt PRIVATE egm_optimizer CLI11::CLI11 nlohmann_json::nlohmann_json)
egm_warnings(egmopt)
set_target_properties(egmopt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
