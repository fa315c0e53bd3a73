# The vehicle-file loader (toml++): host only. betamu-linux, the simulator,
# the replay and the tests load the TOML with it; the ECU build compiles the
# chosen vehicle file into constant data instead (tools/config,
# betamu-config-gen) and never builds or links this library: the image checks
# of firmware/ecu (check_image.sh runtime) fail on any of its symbols.
# The shipped data (default vehicle, scenarios, DBC) is found relative to the
# running program (include/betamu/config/data_dir.hpp, docs/install.md):
# BETAMU_DATA_FROM_BIN is set by cmake/BetamuDataDir.cmake.
if(BETAMU_ECU)
  return()
endif()

add_library(betamu_config STATIC src/loader.cpp src/data_dir.cpp)
target_include_directories(betamu_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_config PUBLIC betamu_params PRIVATE tomlplusplus::tomlplusplus betamu_host_flags)
set_source_files_properties(src/data_dir.cpp PROPERTIES
  COMPILE_DEFINITIONS "BETAMU_DATA_FROM_BIN=\"${BETAMU_DATA_FROM_BIN}\"")
