# warnings, sanitizers and the linker, applied to every Poise target through poise_build_options
add_library(poise_build_options INTERFACE)
target_compile_options(poise_build_options INTERFACE -Wall -Wextra -Wno-deprecated-declarations)
if(POISE_WERROR)
  target_compile_options(poise_build_options INTERFACE -Werror)
endif()
if(POISE_SANITIZE)
  # a report stops the program (and fails the test): nothing is printed and then ignored
  target_compile_options(poise_build_options INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                                                        -fno-omit-frame-pointer)
  target_link_options(poise_build_options INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(POISE_FUZZ)
  # coverage for libFuzzer in every Poise library; the fuzz targets add the fuzzer's main
  target_compile_options(poise_build_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
# lld when it is there (much faster relinks), the toolchain's default linker when it is not
if(POISE_USE_LLD)
  find_program(POISE_LLD_PROGRAM NAMES ld.lld)
  if(POISE_LLD_PROGRAM)
    add_link_options(-fuse-ld=lld)
  else()
    message(STATUS "lld not found: linking with the default linker (install lld for faster relinks)")
  endif()
endif()
