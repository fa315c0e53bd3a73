# The HAL's interface-level code (hal/include): the CAN bit timing calculator.
betamu_add_cpputest(test_can_bit_timing SOURCES test_can_bit_timing.cpp LIBS betamu_hal)
betamu_add_subdirectories()
