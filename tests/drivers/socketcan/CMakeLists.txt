# ONE driver test binary, run on the vcan shim here (its own network
# namespace, so parallel tests do not share a bus) and on a real kernel's vcan
# by tools/qemu-vcan (test_qemu_vcan, LABELS slow).
add_executable(test_socketcan test_socketcan.cpp ${PROJECT_SOURCE_DIR}/tests/support/cpputest_main.cpp)
# The matrix identifiers and receive checks come from the protocol library;
# the driver itself takes an id list.
target_link_libraries(test_socketcan PRIVATE PkgConfig::CPPUTEST betamu_host_flags betamu_socketcan
                      betamu_hal_linux betamu_protocol betamu_task betamu_default_vehicle)
set_target_properties(test_socketcan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_dependencies(test_socketcan vcanshim)

add_test(NAME test_socketcan_shim
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-on-shim $<TARGET_FILE:test_socketcan> -c)
set(_env "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>")
if(BETAMU_SANITIZE)
  # The shim is preloaded before the sanitizer runtime the test links.
  list(APPEND _env "ASAN_OPTIONS=detect_leaks=0:alloc_dealloc_mismatch=0:verify_asan_link_order=0")
endif()
set_tests_properties(test_socketcan_shim PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     ENVIRONMENT "${_env}" TIMEOUT 300)

# The same binaries (this one and the shim's semantics test, tests/drivers/
# vcanshim) on a real kernel's vcan: Debian kernel under QEMU, TCG, about 30 s
# with the kernel cached in build/qemu-vcan, about 50 s on a fresh machine (it
# downloads the kernel package). Once per full check: only in the Debug,
# non-sanitizer build (the host preset); LABELS slow keeps it out of --quick.
if(NOT BETAMU_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME test_qemu_vcan COMMAND ${PROJECT_SOURCE_DIR}/tools/qemu-vcan $<TARGET_FILE:test_socketcan>
                                       $<TARGET_FILE:test_can_raw> -- -c)
  set_tests_properties(test_qemu_vcan PROPERTIES LABELS slow TIMEOUT 900 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
