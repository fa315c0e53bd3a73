# Two independent DBC readers agree on config/can/betamu.dbc and on a DBC with
# the features it does not use (Motorola byte order, extended identifier,
# multiplexing, offsets, a sender-less message): the project's own
# (tools/canlog, printed by dbc-dump) and Debian's python3-canmatrix; and the
# firmware's frame table agrees with canmatrix's messages and cycle times. Skipped
# (exit 77) where python3-canmatrix is not installed (tools/debian-packages-full.txt).
add_executable(dbc-dump dbc_dump.cpp)
target_link_libraries(dbc-dump PRIVATE betamu_json betamu_canlog betamu_protocol CLI11::CLI11 betamu_version betamu_host_flags)
if(EXISTS /usr/bin/python3)
  set(_py /usr/bin/python3)  # Debian's python3, which sees Debian's python3-canmatrix
else()
  find_package(Python3 COMPONENTS Interpreter)
  set(_py ${Python3_EXECUTABLE})
endif()
if(_py)
  add_test(NAME dbc_canmatrix_agreement
           COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_canmatrix.py $<TARGET_FILE:dbc-dump>
                   ${PROJECT_SOURCE_DIR}/config/can/betamu.dbc ${CMAKE_CURRENT_SOURCE_DIR}/features.dbc
                   --frame-table ${PROJECT_SOURCE_DIR}/config/can/betamu.dbc)
  set_tests_properties(dbc_canmatrix_agreement PROPERTIES SKIP_RETURN_CODE 77)
endif()
