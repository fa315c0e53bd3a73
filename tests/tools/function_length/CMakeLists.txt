# No function in firmware/core, firmware/task and firmware/protocol is longer
# than 80 lines (tools/function-length; the allow-list is commented and meant
# to be empty). The self-test checks the parser on tricky constructs (braces in
# comments, strings and character literals, constructor initialiser lists,
# lambdas, trailing return types, digit separators); the last test proves that
# an 81-line function fails the check.
set(_tool ${PROJECT_SOURCE_DIR}/tools/function-length)
add_test(NAME function_length
         COMMAND python3 ${_tool} --root ${PROJECT_SOURCE_DIR} --report 60
                 --allow ${CMAKE_CURRENT_SOURCE_DIR}/allow.txt
                 ${PROJECT_SOURCE_DIR}/firmware/core ${PROJECT_SOURCE_DIR}/firmware/task
                 ${PROJECT_SOURCE_DIR}/firmware/protocol)
add_test(NAME function_length_self_test COMMAND python3 ${_tool} --self-test)
set(_long ${CMAKE_CURRENT_BINARY_DIR}/long_function.cpp)
add_test(NAME function_length_fails_over_limit
         COMMAND sh -c "{ echo 'namespace x {'; echo 'void f() {'; i=0; while [ $i -lt 79 ]; do echo '  g();'; i=$((i+1)); done; echo '}'; echo '}'; } > ${_long}; python3 ${_tool} ${_long} 2>&1 | grep -q 'f is 81 lines, over the limit of 80'; s=$?; python3 ${_tool} ${_long} >/dev/null 2>&1; test $? -eq 1 && test $s -eq 0")
