# egm_solver: one design x one operating condition -> Result (the physics;
# it reads no files but its FE cache, and draws nothing). Sources by domain,
# in the order the data flows: geometry/ fluid/ film/ cavitation/ contact/
# structure/ thermal/ balance/ march/ leakage/ fixed_gap/.
file(GLOB_RECURSE EGM_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(egm_solver STATIC ${EGM_SOLVER_SOURCES})
target_include_directories(egm_solver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(egm_solver
  PUBLIC Eigen3::Eigen
  PRIVATE egm_suitesparse TBB::tbb Boost::headers)
egm_warnings(egm_solver)
