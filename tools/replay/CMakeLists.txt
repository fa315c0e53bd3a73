# betamu-replay: the control task on a virtual clock over a candump log;
# betamu-decode: betamu's published frames of a candump log as CSV.
add_library(betamu_replay STATIC src/replay.cpp src/decode.cpp src/summary.cpp)
target_include_directories(betamu_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_replay PUBLIC betamu_json betamu_task betamu_canlog betamu_protocol betamu_params
                      PRIVATE betamu_host_flags)

add_executable(betamu-replay src/replay_main.cpp)
target_link_libraries(betamu-replay PRIVATE betamu_replay betamu_config CLI11::CLI11 betamu_version
                      betamu_host_flags)

add_executable(betamu-decode src/decode_main.cpp)
target_link_libraries(betamu-decode PRIVATE betamu_replay CLI11::CLI11 betamu_version
                      betamu_host_flags)

# betamu-batch: many logs, N at a time, each by the betamu-replay beside it (docs/batch.md).
add_executable(betamu-batch src/batch_main.cpp)
target_link_libraries(betamu-batch PRIVATE betamu_json CLI11::CLI11 betamu_version betamu_host_flags)
add_dependencies(betamu-batch betamu-replay)
