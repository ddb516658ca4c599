dembeam_add_test(test_app SOURCES test_cli.cpp test_kill_resume.cpp test_faults.cpp test_interrupt.cpp LIBS dembeam_core)
target_compile_definitions(test_app PRIVATE DEMBEAM_EXE="$<TARGET_FILE:dembeam>")
add_dependencies(test_app dembeam)
