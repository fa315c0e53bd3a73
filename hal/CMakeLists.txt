# HAL interface headers (hal/include) and one folder per backend.
add_library(betamu_hal INTERFACE)
target_include_directories(betamu_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
betamu_add_subdirectories()
