# dembeam_core: shared utilities (status, checks, logging, CSV/JSON writers, TOML reading with
# validation reports, atomic files, progress). Depends on no other dembeam library.
add_library(dembeam_core STATIC
  log.cpp
  blob.cpp
  cache_store.cpp
  table_writer.cpp
  output_dir.cpp
  progress.cpp
  problem.cpp
  toml_reader.cpp
  interrupt.cpp
  plot_script.cpp
  run_frame.cpp
)
target_link_libraries(dembeam_core PUBLIC dembeam_options tomlplusplus::tomlplusplus)
# Plot scripts are found in the source tree (scripts/) first.
set_source_files_properties(plot_script.cpp PROPERTIES COMPILE_DEFINITIONS DEMBEAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
