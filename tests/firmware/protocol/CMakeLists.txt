betamu_add_cpputest(test_can_matrix SOURCES test_can_matrix.cpp LIBS betamu_protocol)
betamu_add_cpputest(test_rx_check SOURCES test_rx_check.cpp LIBS betamu_protocol)
# The codec against config/can/betamu.dbc (read with the host DBC reader).
betamu_add_cpputest(test_dbc_agreement SOURCES test_dbc_agreement.cpp
                    LIBS betamu_protocol betamu_canlog)
# The frame table: an added row reaches the filters, expected inputs and checks.
betamu_add_cpputest(test_frame_table SOURCES test_frame_table.cpp LIBS betamu_protocol)
