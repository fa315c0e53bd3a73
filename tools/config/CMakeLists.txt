# The ECU build's generator: the chosen vehicle file (loaded by the host-only
# loader, firmware/config) as constant data.
add_executable(betamu-config-gen src/config_gen.cpp)
target_link_libraries(betamu-config-gen PRIVATE betamu_config CLI11::CLI11 betamu_version betamu_host_flags)

# The chosen vehicle file as constant data, for code that is built into this
# host build (tests compare it with the loader). The ECU build runs the host
# build's betamu-config-gen the same way.
set(_gen_dir ${PROJECT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${_gen_dir}/betamu/build_params.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}/betamu
  COMMAND betamu-config-gen ${BETAMU_VEHICLE_FILE} ${_gen_dir}/betamu/build_params.hpp
  DEPENDS betamu-config-gen ${BETAMU_VEHICLE_FILE}
  COMMENT "Generating build_params.hpp from ${BETAMU_VEHICLE_FILE}")
add_custom_target(betamu_build_params_gen DEPENDS ${_gen_dir}/betamu/build_params.hpp)
add_library(betamu_build_params INTERFACE)
target_include_directories(betamu_build_params INTERFACE ${_gen_dir})
target_link_libraries(betamu_build_params INTERFACE betamu_params)
add_dependencies(betamu_build_params betamu_build_params_gen)

# The default vehicle (config/vehicles/compact-4wm-ev.toml, whatever
# BETAMU_VEHICLE_FILE is) as constant data: kDefaultVehicle and
# default_params() for host code and tests that need the default vehicle
# without loading its file. Its numbers are in that file only.
set(_default_vehicle ${PROJECT_SOURCE_DIR}/config/vehicles/compact-4wm-ev.toml)
add_custom_command(
  OUTPUT ${_gen_dir}/betamu/default_vehicle.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}/betamu
  COMMAND betamu-config-gen --default-vehicle ${_default_vehicle} ${_gen_dir}/betamu/default_vehicle.hpp
  DEPENDS betamu-config-gen ${_default_vehicle}
  COMMENT "Generating default_vehicle.hpp from ${_default_vehicle}")
add_custom_target(betamu_default_vehicle_gen DEPENDS ${_gen_dir}/betamu/default_vehicle.hpp)
add_library(betamu_default_vehicle INTERFACE)
target_include_directories(betamu_default_vehicle INTERFACE ${_gen_dir})
target_link_libraries(betamu_default_vehicle INTERFACE betamu_params)
add_dependencies(betamu_default_vehicle betamu_default_vehicle_gen)
