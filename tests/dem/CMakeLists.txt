dembeam_add_test(test_dem SOURCES test_main.cpp test_contact.cpp test_engine.cpp test_checkpoint_robust.cpp test_stiffness_factors.cpp
                 test_initial_overlap.cpp
                 LIBS dembeam_dem)
target_compile_options(test_dem PRIVATE $<$<CONFIG:Release>:-O3>)
