# The fixed-rate control task (docs/control-task.md): the same code on the ECU, in
# betamu-linux and in betamu-replay.

# The status table alone (pure logic).
add_library(betamu_task_status STATIC src/status.cpp)
target_include_directories(betamu_task_status PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_task_status PRIVATE betamu_firmware_flags)

# The software version BETAMU_INFO publishes (project(VERSION), each part 0..255).
foreach(_part MAJOR MINOR PATCH)
  if(PROJECT_VERSION_${_part} GREATER 255)
    message(FATAL_ERROR "project version part ${_part} does not fit BETAMU_INFO's byte")
  endif()
endforeach()
configure_file(sw_version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/betamu/task/sw_version.hpp @ONLY)

add_library(betamu_task STATIC src/control_task.cpp src/tick_loop.cpp)
target_include_directories(betamu_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(betamu_task
  PUBLIC betamu_task_status betamu_protocol betamu_core betamu_params betamu_hal
  PRIVATE betamu_firmware_flags)
