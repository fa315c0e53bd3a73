# tools/vcan --ns NAME: one NAME shares a bus, different NAMEs (and the
# default namespace) do not (skipped where network namespaces cannot be made).
add_test(NAME vcan_named_namespaces
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_vcan_ns.sh ${PROJECT_SOURCE_DIR}/tools/vcan
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(vcan_named_namespaces PROPERTIES
  ENVIRONMENT "VCANSHIM_LIB=$<TARGET_FILE:vcanshim>" SKIP_RETURN_CODE 77 TIMEOUT 120)
