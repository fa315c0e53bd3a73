# Tests of the estimation core (firmware/core).
betamu_add_cpputest(test_core_tire SOURCES test_tire.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_observer SOURCES test_observer.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_observer_model_mu SOURCES test_observer_model_mu.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_speed SOURCES test_speed.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_mu SOURCES test_mu.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_cornering_adaptation SOURCES test_cornering_adaptation.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_offsets SOURCES test_offsets.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_plausibility SOURCES test_plausibility.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_robustness SOURCES test_robustness.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_status SOURCES test_status.cpp LIBS betamu_core)
# No allocation in a step: the core's sources compiled with Eigen's runtime
# malloc guard, a counting operator new and malloc, no CppUTest, no sanitizer.
get_target_property(_core_sources betamu_core SOURCES)
list(TRANSFORM _core_sources PREPEND ${PROJECT_SOURCE_DIR}/firmware/core/)
betamu_add_cpputest(test_core_alloc SOURCES test_alloc.cpp ${_core_sources} NO_MAIN NO_SANITIZER
                    LIBS betamu_params Eigen3::Eigen)
if(TARGET test_core_alloc)  # not in the sanitizer build (NO_SANITIZER)
  target_include_directories(test_core_alloc PRIVATE ${PROJECT_SOURCE_DIR}/firmware/core/include)
  target_compile_definitions(test_core_alloc PRIVATE EIGEN_RUNTIME_NO_MALLOC
                             EIGEN_NO_MALLOC_IN_FIXED_SIZE=1)
endif()
# Instruction-count benchmark of Estimator::step (callgrind; docs/observer.md).
add_executable(core-step-bench step_bench.cpp)
target_link_libraries(core-step-bench PRIVATE betamu_core betamu_default_vehicle CLI11::CLI11 betamu_version betamu_host_flags)
set_target_properties(core-step-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The stages of Estimator::step on their own (signals.cpp, loads.cpp,
# drive_force.cpp; the others have their own suites above).
betamu_add_cpputest(test_core_estimator SOURCES test_estimator.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_loads SOURCES test_loads.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_drive_force SOURCES test_drive_force.cpp LIBS betamu_core)
