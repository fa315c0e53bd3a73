# The candump line grammar (header-only, no heap, no exceptions): parsed and
# formatted by the same code on the host (tools/canlog) and on the target
# (firmware/ecu/mps2, the on-target replay).
add_library(betamu_candump INTERFACE)
target_include_directories(betamu_candump INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_candump INTERFACE betamu_hal)
