# dembeam_core: shared utilities (status, checks, logging, CSV/JSON writers, TOML reading with
# validation reports, atomic files, progress). Depends on no other dembeam library.
add_library(dembeam_core STATIC
  log.cpp
  table_writer.cpp
  output_dir.cpp
  progress.cpp
  toml_reader.cpp
  interrupt.cpp
)
target_link_libraries(dembeam_core PUBLIC dembeam_options tomlplusplus::tomlplusplus)
