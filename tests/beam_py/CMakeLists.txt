# test_beam_py: unit tests of the p–y spring library (beam/py).
dembeam_add_test(test_beam_py
  SOURCES
    main.cpp
    test_api_sand.cpp
    test_gravel.cpp
    test_clay_reese_table.cpp
    test_tangents.cpp
    test_history.cpp
    test_factory.cpp
  LIBS dembeam_beam_py)
