# dembeam_beam_py: the p–y spring library (linear, API RP 2A sand, Reese 1974 sand, Matlock 1970
# clay, PCHIP table, the seed's fitted gravel equations), the bounding-backbone unloading rule,
# PySpring and the spring factory. Depends on core and the header beam/soil_reaction.hpp only.
add_library(dembeam_beam_py STATIC
  py_common.cpp
  linear_py.cpp
  api_sand.cpp
  reese_sand.cpp
  matlock_clay.cpp
  table_py.cpp
  gravel_fitted.cpp
  py_curve.cpp
  py_history.cpp
  py_spring.cpp
  factory.cpp
)
target_link_libraries(dembeam_beam_py PUBLIC dembeam_core dembeam_options)
