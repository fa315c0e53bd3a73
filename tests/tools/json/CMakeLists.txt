betamu_add_cpputest(test_json SOURCES test_json.cpp LIBS betamu_json)
