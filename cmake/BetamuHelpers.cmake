# Helpers shared by every CMakeLists.txt of betamu.

# Adds every direct sub-folder of the current source folder that has a
# CMakeLists.txt, in alphabetical order. Components therefore need no line in
# their parent's CMakeLists.txt (targets may be referenced before they are
# defined; CMake resolves names at generate time).
function(betamu_add_subdirectories)
  file(GLOB _children LIST_DIRECTORIES true CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _children)
  foreach(_child IN LISTS _children)
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_child}
       AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_child}/CMakeLists.txt)
      add_subdirectory(${_child})
    endif()
  endforeach()
endfunction()

# The firmware rules (README, "Firmware rules"): single precision, no implicit conversions,
# no exceptions, no RTTI. Link this INTERFACE target PRIVATE into every library
# under firmware/, hal/ and drivers/ (code that runs on the ECU or in
# betamu-linux).
if(NOT TARGET betamu_firmware_flags)
  add_library(betamu_firmware_flags INTERFACE)
  target_compile_options(betamu_firmware_flags INTERFACE
    -Wall -Wextra -Werror -Wshadow -Wconversion -Wfloat-conversion
    -Wdouble-promotion
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
  # Host programs and tests: strict, but they may use exceptions and doubles.
  add_library(betamu_host_flags INTERFACE)
  target_compile_options(betamu_host_flags INTERFACE -Wall -Wextra -Werror -Wshadow)
endif()

# betamu_add_cpputest(NAME SOURCES a.cpp ... [LIBS lib ...] [NO_SANITIZER]
#                     [LABELS l ...])
# Builds a CppUTest executable with the shared main (tests/support) and
# registers it with ctest. NO_SANITIZER skips the test in sanitizer builds
# (allocation-counting tests: a counting global malloc, AddressSanitizer's
# interceptors and CppUTest's operator new overloads do not mix).
function(betamu_add_cpputest name)
  cmake_parse_arguments(T "NO_SANITIZER;NO_MAIN" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(T_NO_SANITIZER AND BETAMU_SANITIZE)
    return()
  endif()
  set(_main)
  if(NOT T_NO_MAIN)
    set(_main ${PROJECT_SOURCE_DIR}/tests/support/cpputest_main.cpp)
  endif()
  add_executable(${name} ${T_SOURCES} ${_main})
  # Tests may start from the default vehicle (betamu/default_vehicle.hpp).
  target_link_libraries(${name} PRIVATE PkgConfig::CPPUTEST betamu_host_flags betamu_default_vehicle ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    BETAMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BETAMU_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name} -c)
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()
