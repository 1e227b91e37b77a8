# egm_solver: one design x one operating condition -> Result.
file(GLOB_RECURSE EGM_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(egm_solver STATIC ${EGM_SOLVER_SOURCES})
target_include_directories(egm_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(egm_solver
  PUBLIC Eigen3::Eigen
  PUBLIC tomlplusplus::tomlplusplus
  PRIVATE egm_suitesparse TBB::tbb nlohmann_json::nlohmann_json
          PNG::PNG Boost::headers)
egm_warnings(egm_solver)
