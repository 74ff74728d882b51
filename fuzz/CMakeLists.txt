# fuzz: one libFuzzer target per reader (docs/reliability.md), built with -DGENU_FUZZ=ON in a
# clang build tree of its own; fuzz/run.sh builds and runs them on the seed corpora in
# fuzz/corpus/<target>/.
set(GENU_FUZZ_TARGETS)
function(genu_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(GENU_FUZZ_TARGETS ${GENU_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

genu_fuzz_target(fuzz_config LIBS genu_model)
genu_fuzz_target(fuzz_specs LIBS genu_calibrate genu_sweep)
genu_fuzz_target(fuzz_stl LIBS genu_model)
genu_fuzz_target(fuzz_trial_table LIBS genu_model)
genu_fuzz_target(fuzz_picked_points LIBS genu_import)
genu_fuzz_target(fuzz_osim LIBS genu_import)
genu_fuzz_target(fuzz_journal LIBS genu_sweep)
genu_fuzz_target(fuzz_results LIBS genu_sweep)
add_custom_target(fuzz_targets DEPENDS ${GENU_FUZZ_TARGETS})
