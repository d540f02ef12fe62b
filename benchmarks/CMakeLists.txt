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
poise_add_benchmark(bench_ml)
target_link_libraries(bench_ml PRIVATE poise_ml)
# whole processes of the poise binary: batch forms and serve against one process per query
poise_add_benchmark(bench_cli)
target_compile_definitions(bench_cli PRIVATE POISE_BINARY="$<TARGET_FILE:poise>")
add_dependencies(bench_cli poise)
