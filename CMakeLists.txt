cmake_minimum_required(VERSION 3.25)
project(betamu VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BETAMU_TESTS "Build the host unit tests" ON)
option(BETAMU_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BETAMU_ECU "Cross build for the Cortex-M4F ECU (firmware only)" OFF)
set(BETAMU_VEHICLE_FILE "${PROJECT_SOURCE_DIR}/config/vehicles/compact-4wm-ev.toml"
    CACHE FILEPATH "Vehicle file compiled into the ECU image")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(BetamuHelpers)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

if(BETAMU_SANITIZE)
  # vptr checks need RTTI, which firmware code is built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
endif()

# Eigen is header-only; its imported target's include directory is a SYSTEM
# directory, so its own warnings do not trip -Werror.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(NOT BETAMU_ECU)
  find_package(PkgConfig REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(ZLIB REQUIRED)  # gzip-compressed logs (tools/canlog)
  if(BETAMU_TESTS)
    # Debian 12's CppUTestConfig.cmake is broken; pkg-config works.
    pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
    enable_testing()
  endif()
endif()

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(drivers)
if(NOT BETAMU_ECU)
  add_subdirectory(tools)
  if(BETAMU_TESTS)
    add_subdirectory(tests)
  endif()
endif()
