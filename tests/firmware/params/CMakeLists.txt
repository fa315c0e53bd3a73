betamu_add_cpputest(test_params SOURCES test_params.cpp LIBS betamu_params)
