// Catch2 main of test_beam_py.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
