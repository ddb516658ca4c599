# Studies of the pile solver (not tests; built with the project).
add_executable(beam_residual_floor residual_floor.cpp)
target_link_libraries(beam_residual_floor PRIVATE dembeam_beam dembeam_beam_py dembeam_options)
