# JSON text for the host programs' machine-readable outputs (--summary-json,
# betamu-batch's job list, the DBC dump of the agreement test): header only.
add_library(betamu_json INTERFACE)
target_include_directories(betamu_json INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
