# Estimation core: tire model, loads, driving-force observer, speed,
# mu identification, sensor offsets, the beta observer and the top-level
# Estimator. Allocation-free, single precision, fixed-size Eigen.
add_library(betamu_core STATIC
  src/tire.cpp
  src/loads.cpp
  src/drive_force.cpp
  src/speed.cpp
  src/mu_estimator.cpp
  src/cornering_adaptation.cpp
  src/plausibility.cpp
  src/signals.cpp
  src/offsets.cpp
  src/observer.cpp
  src/estimator.cpp)
target_include_directories(betamu_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_core PUBLIC betamu_params Eigen3::Eigen PRIVATE betamu_firmware_flags)
# Fixed-size Eigen only: no dynamic allocation may hide inside Eigen.
target_compile_definitions(betamu_core PUBLIC EIGEN_NO_MALLOC_IN_FIXED_SIZE=1)
