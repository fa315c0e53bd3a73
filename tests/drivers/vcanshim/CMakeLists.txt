# The shim's own semantics: SocketCAN raw sockets at the socket API (no betamu
# driver). The same binary runs on the shim here (its own network namespace)
# and on a real kernel's vcan in tools/qemu-vcan (test_qemu_vcan), so what
# passes on both is what the shim reproduces faithfully.
add_executable(test_can_raw test_can_raw.cpp ${PROJECT_SOURCE_DIR}/tests/support/cpputest_main.cpp)
target_link_libraries(test_can_raw PRIVATE PkgConfig::CPPUTEST betamu_host_flags)
set_target_properties(test_can_raw PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(test_can_raw vcanshim)

add_test(NAME test_can_raw_shim
         COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/socketcan/run-on-shim $<TARGET_FILE:test_can_raw> -c)
set(_env "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>")
if(BETAMU_SANITIZE)
  list(APPEND _env "ASAN_OPTIONS=detect_leaks=0:alloc_dealloc_mismatch=0:verify_asan_link_order=0")
endif()
set_tests_properties(test_can_raw_shim PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     ENVIRONMENT "${_env}" TIMEOUT 120)
