dembeam_add_test(test_core SOURCES test_core.cpp LIBS dembeam_core)
