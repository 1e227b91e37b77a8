# egm_report: what the verbs write -- summary.json, CSV, VTK -- and the
# pictures (PNG; the only library that links libpng).
file(GLOB_RECURSE EGM_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(egm_report STATIC ${EGM_REPORT_SOURCES})
target_include_directories(egm_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(egm_report PUBLIC egm_solver PRIVATE PNG::PNG nlohmann_json::nlohmann_json)
egm_warnings(egm_report)
