# docs/csv-columns.md documents every column of the three CSVs the programs
# write (replay, truth, decoded), in their order, each with a unit.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME csv_columns_documented
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_csv_columns.py ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE_DIR:betamu-sim> ${CMAKE_CURRENT_BINARY_DIR}/work)
endif()
