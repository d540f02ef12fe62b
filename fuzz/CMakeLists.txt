# libFuzzer targets for every parser of outside data (-DPOISE_FUZZ=ON, clang only); each is built with
# AddressSanitizer + UndefinedBehaviorSanitizer (POISE_SANITIZE). scripts/hardening.sh runs them.
function(poise_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} poise_build_options)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

poise_add_fuzzer(fuzz_scene poise_core)
poise_add_fuzzer(fuzz_cloud poise_core)
poise_add_fuzzer(fuzz_mesh poise_core)
poise_add_fuzzer(fuzz_dataset poise_core)
# the headless front end's inputs: serve's requests, --poses / --queries lines, --placement files
poise_add_fuzzer(fuzz_serve poise_cli)
target_compile_definitions(fuzz_serve PRIVATE POISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
poise_add_fuzzer(fuzz_lines poise_cli)
poise_add_fuzzer(fuzz_placement poise_cli)
if(POISE_BUILD_ML)
  poise_add_fuzzer(fuzz_model poise_ml)
endif()
