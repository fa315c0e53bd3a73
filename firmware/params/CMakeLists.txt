# The parameter struct and its schema (header only).
add_library(betamu_params INTERFACE)
target_include_directories(betamu_params INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
