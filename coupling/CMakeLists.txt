# dembeam_coupling: the only place where dem/ and beam/ meet; also the case schema (TOML ->
# typed specs) and the run drivers the CLI calls.
add_library(dembeam_coupling STATIC
  case_loader.cpp
)
target_link_libraries(dembeam_coupling PUBLIC dembeam_beam dembeam_beam_py dembeam_core dembeam_options)
