# egm_input: design files (TOML), the CSV tables they name, the strict TOML
# reader the study files use too. Every bad input is an egm::InputError
# naming the file, the line and the key.
file(GLOB_RECURSE EGM_INPUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(egm_input STATIC ${EGM_INPUT_SOURCES})
target_include_directories(egm_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(egm_input PUBLIC egm_solver tomlplusplus::tomlplusplus)
egm_warnings(egm_input)
