# Vehicle simulator: library betamu_sim and program betamu-sim.
# Host code (double precision, standard library). It shares the protocol codec,
# the candump log writer and the configuration loader, never the observer.
add_library(betamu_sim STATIC
  src/tire.cpp
  src/profile.cpp
  src/vehicle_model.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/truth_csv.cpp
  src/calibration.cpp)
target_include_directories(betamu_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The shipped scenarios: betamu::config::data_dir()/scenarios (docs/install.md).
target_link_libraries(betamu_sim PUBLIC betamu_params betamu_protocol
                      PRIVATE betamu_config tomlplusplus::tomlplusplus betamu_host_flags)

# Sensor messages as CAN frames (shared codec) and candump logs.
add_library(betamu_sim_can STATIC src/can_output.cpp)
target_link_libraries(betamu_sim_can PUBLIC betamu_sim betamu_protocol betamu_hal
                      PRIVATE betamu_canlog betamu_host_flags)

add_executable(betamu-sim src/main.cpp)
target_link_libraries(betamu-sim PRIVATE betamu_sim_can betamu_config CLI11::CLI11 betamu_version
                      betamu_host_flags)
