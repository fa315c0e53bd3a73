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
# -ffp-contract=off: no fused multiply-add (VFMA) where the source has a
# multiplication and an addition. GCC fuses by default in C++ (the FPv4-SP
# has VFMA; x86-64 without -mfma has none), which rounds differently from the
# host build: the on-target replay then drifts from the host replay at the
# observer's discrete decisions (measured: 82 % of frames within one raw step
# on sine_dwell_80kmh with fusion, see docs/ecu.md). The ECU computes what the
# host tests and replay verified.
set(CMAKE_C_FLAGS_INIT "${BETAMU_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT
    "${BETAMU_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fstack-usage -ffp-contract=off")
set(CMAKE_ASM_FLAGS_INIT "${BETAMU_ARM_CPU_FLAGS}")
# newlib-nano. The startup code is the project's own (firmware/ecu), hence
# -nostartfiles. No system-call layer here: the QEMU images add
# --specs=rdimon.specs (semihosting exit, abort, write) themselves; the
# production image links none, so any system call newlib would need is a
# link error.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${BETAMU_ARM_CPU_FLAGS} -nostartfiles --specs=nano.specs -Wl,--gc-sections")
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
