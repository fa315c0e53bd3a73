# The fault catalogue (docs/plausibility.md): simulator frames of a base
# scenario, a fault injector on the frame stream, the control task in
# process, and the comparison with the fault-free run of the same frames.
add_library(betamu_fault_harness STATIC fault_harness.cpp)
target_include_directories(betamu_fault_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(betamu_fault_harness PUBLIC betamu_sim_can betamu_task betamu_config
                      PRIVATE betamu_host_flags)
target_compile_definitions(betamu_fault_harness PRIVATE BETAMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

betamu_add_cpputest(test_fault_catalogue SOURCES test_fault_catalogue.cpp LIBS betamu_fault_harness)
betamu_add_cpputest(test_fault_catalogue_slow SOURCES test_fault_catalogue_slow.cpp
                    LIBS betamu_fault_harness LABELS slow)
