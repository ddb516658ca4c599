# Tools that are not tests: measurement drivers and demonstrations, built with the project.
add_subdirectory(beam)
add_subdirectory(dem)
add_subdirectory(hybrid)
