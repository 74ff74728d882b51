# Google Benchmark suites; run with build/benchmarks/<name>. Figures are quoted in README.md.
function(genu_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE genu_engine benchmark::benchmark benchmark::benchmark_main)
endfunction()

genu_benchmark(contact_benchmark contact_benchmark.cc)
genu_benchmark(ligament_benchmark ligament_benchmark.cc)
genu_benchmark(engine_benchmark engine_benchmark.cc)
genu_benchmark(integrator_benchmark integrator_benchmark.cc)
genu_benchmark(sweep_benchmark sweep_benchmark.cc)
target_link_libraries(sweep_benchmark PRIVATE genu_sweep)
genu_benchmark(calibrate_benchmark calibrate_benchmark.cc)
target_link_libraries(calibrate_benchmark PRIVATE genu_calibrate)
