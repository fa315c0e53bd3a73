# Cross toolchain for the betamu ECU: Cortex-M4F (ARMv7E-M, single-precision
# FPv4-SP-D16, hard-float ABI), GNU Arm Embedded toolchain from Debian
# (gcc-arm-none-eabi, libnewlib-arm-none-eabi), newlib-nano.
#
#   cmake --preset ecu     (sets this file, BETAMU_ECU=ON and build/ecu)
#
# The image runs under qemu-system-arm -machine mps2-an386 (docs/ecu.md).
# No libstdc++ archive is needed (Debian's libstdc++-arm-none-eabi-dev gives
# the C++ headers only): firmware uses no exceptions, RTTI, iostreams or heap,
# so C++ executables are linked through the C driver against newlib-nano,
# libm and libgcc, and a missing runtime symbol is a link error, not a silent
# pull-in.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

find_program(BETAMU_ARM_GCC arm-none-eabi-gcc)
find_program(BETAMU_ARM_GXX arm-none-eabi-g++)
if(NOT BETAMU_ARM_GCC OR NOT BETAMU_ARM_GXX)
  message(FATAL_ERROR "arm-none-eabi-gcc/g++ not found: apt-get install gcc-arm-none-eabi "
                      "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-dev (tools/debian-packages-full.txt)")
endif()
set(CMAKE_C_COMPILER ${BETAMU_ARM_GCC})
set(CMAKE_CXX_COMPILER ${BETAMU_ARM_GXX})
set(CMAKE_ASM_COMPILER ${BETAMU_ARM_GCC})

# The compiler checks build a static library: no startup code or linker
# script exists at that point.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(BETAMU_ARM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${BETAMU_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${BETAMU_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${BETAMU_ARM_CPU_FLAGS}")
# newlib-nano; rdimon provides the semihosting system calls (exit, abort,
# write) to anything in newlib that needs them. The startup code is the
# project's own (firmware/ecu), hence -nostartfiles.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${BETAMU_ARM_CPU_FLAGS} -nostartfiles --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections")
set(CMAKE_C_STANDARD_LIBRARIES_INIT "-lm")
set(CMAKE_CXX_STANDARD_LIBRARIES_INIT "-lm")
# Link C++ executables with the C driver (no -lstdc++, see above).
set(CMAKE_CXX_LINK_EXECUTABLE
    "${BETAMU_ARM_GCC} <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES>")

# Programs (the host's code generator, qemu) come from the host; libraries and
# headers must not (Eigen's headers are architecture independent and found
# through its CMake package, which stays searchable on the host).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE NEVER)
