cmake_minimum_required(VERSION 3.25)
project(betamu VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BETAMU_TESTS "Build the host unit tests" ON)
option(BETAMU_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BETAMU_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; preset host-fuzz)" OFF)
option(BETAMU_ECU "Cross build for the Cortex-M4F ECU (firmware only)" OFF)
set(BETAMU_VEHICLE_FILE "${PROJECT_SOURCE_DIR}/config/vehicles/compact-4wm-ev.toml"
    CACHE FILEPATH "Vehicle file compiled into the ECU image")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
# find_package looks in the system's directories only, never in the user's
# package registry (~/.cmake/packages), which can point at any build tree on
# the machine (docs/install.md, "What the README's commands touch").
set(CMAKE_FIND_USE_PACKAGE_REGISTRY OFF)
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

if(BETAMU_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BETAMU_FUZZ needs clang (libFuzzer): use the host-fuzz preset")
  endif()
  # Every library gets libFuzzer's coverage instrumentation (fuzzer-no-link)
  # and ASan/UBSan; only the targets of tests/fuzz link libFuzzer's main. vptr
  # checks need RTTI, which firmware code is built without (as in host-asan).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
  # Assertions on (RelWithDebInfo defines NDEBUG): the fuzzer checks them too.
  add_compile_options(-UNDEBUG)
  # toml++ compiled into the code that includes it (header-only mode) instead
  # of Debian's shared library: the same 3.3.0 source, but instrumented, so
  # that the fuzzer sees a fault inside the parser (an assertion, an
  # out-of-bounds read, undefined behaviour) rather than only its result. The
  # config file of the package defines this target only when it is absent.
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  set_target_properties(tomlplusplus::tomlplusplus PROPERTIES
    INTERFACE_COMPILE_DEFINITIONS "TOML_HEADER_ONLY=1")
endif()

# Eigen is header-only; its imported target's include directory is a SYSTEM
# directory, so its own warnings do not trip -Werror.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(NOT BETAMU_ECU)
  find_package(PkgConfig REQUIRED)
  find_package(tomlplusplus REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(ZLIB REQUIRED)  # gzip-compressed logs (tools/canlog)
  if(BETAMU_TESTS OR BETAMU_FUZZ)
    enable_testing()
  endif()
  if(BETAMU_TESTS)
    # Debian 12's CppUTestConfig.cmake is broken; pkg-config works.
    pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
    enable_testing()
  endif()
endif()

if(NOT BETAMU_ECU)
  include(BetamuDataDir)  # BETAMU_DATA_FROM_BIN, BUILD/share/betamu (docs/install.md)
endif()

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(drivers)
if(NOT BETAMU_ECU)
  add_subdirectory(tools)
  if(BETAMU_TESTS)
    add_subdirectory(tests)
  endif()
  if(BETAMU_FUZZ AND NOT BETAMU_TESTS)
    add_subdirectory(tests/fuzz)  # with BETAMU_TESTS, tests/ adds it
  endif()
endif()

if(NOT BETAMU_ECU)
  include(BetamuInstall)  # cmake --install, cpack -G DEB (docs/install.md)
endif()
