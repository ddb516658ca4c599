# libFuzzer targets (clang only): configure with -DDEMBEAM_FUZZ=ON and CXX=clang++.
# scripts/fuzz.sh builds and runs them. make_checkpoint_seeds and make_saved_seeds (plain
# programs) write the seed corpora with the current build's formats (tests/fuzz/README.md).
set(_engine_targets case_loader checkpoint blob)
# one target per saved format (core/blob kinds) and the semantic resume target
set(_saved_targets packing triaxial_result py_cell_state curve_set scheme_b full_dem_checkpoint cache_entry
    resume_semantic)
foreach(t ${_engine_targets} ${_saved_targets})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_case_loader PRIVATE dembeam_coupling dembeam_options)
target_link_libraries(fuzz_checkpoint PRIVATE dembeam_dem dembeam_options)
target_link_libraries(fuzz_blob PRIVATE dembeam_core dembeam_options)
foreach(t ${_saved_targets})
  target_link_libraries(fuzz_${t} PRIVATE dembeam_coupling dembeam_options)
endforeach()
add_executable(make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(make_checkpoint_seeds PRIVATE dembeam_dem dembeam_options)
add_executable(make_saved_seeds make_saved_seeds.cpp)
target_link_libraries(make_saved_seeds PRIVATE dembeam_coupling dembeam_options)
