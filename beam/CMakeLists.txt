# dembeam_beam: finite-element Euler–Bernoulli pile on p–y springs (KINSOL + KLU).
# beam/py/ (the p–y spring library) is its own target, dembeam_beam_py.
add_subdirectory(py)
# (the beam FE sources are added below by the beam work)
