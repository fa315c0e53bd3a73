# Estimation core (issue 3). Header-only placeholder until the core lands.
add_library(betamu_core INTERFACE)
target_include_directories(betamu_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_core INTERFACE betamu_params Eigen3::Eigen)
