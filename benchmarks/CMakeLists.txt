# Google Benchmark executables (never timed assertions in tests)
find_package(benchmark REQUIRED)

function(poise_add_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE poise_core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE POISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

poise_add_benchmark(bench_clouds)
poise_add_benchmark(bench_statics)
poise_add_benchmark(bench_planner)
poise_add_benchmark(bench_engines)
