# Accuracy evaluation against the simulator's truth.
add_library(betamu_eval STATIC src/metrics.cpp)
target_include_directories(betamu_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_eval PRIVATE betamu_host_flags)

add_executable(betamu-eval src/eval_main.cpp)
target_link_libraries(betamu-eval PRIVATE betamu_eval CLI11::CLI11 betamu_version betamu_host_flags)
