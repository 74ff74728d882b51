# Compiler flags: Release -O3 with an AVX2/FMA baseline by default, -march=native on request,
# Debug with AddressSanitizer + UndefinedBehaviorSanitizer when GENU_SANITIZE is on.
set(GENU_ARCH_FLAGS -mavx2 -mfma)
if(GENU_NATIVE)
  set(GENU_ARCH_FLAGS -march=native)
endif()
set(GENU_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

add_compile_options(${GENU_ARCH_FLAGS} ${GENU_WARNING_FLAGS})
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

if(GENU_SANITIZE)
  set(GENU_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
  add_compile_options(${GENU_SANITIZER_FLAGS})
  add_link_options(${GENU_SANITIZER_FLAGS})
endif()

# The fuzz build (fuzz/run.sh): every library instrumented for libFuzzer's coverage and checked
# by AddressSanitizer and UndefinedBehaviorSanitizer; the fuzz targets link libFuzzer's main.
if(GENU_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GENU_FUZZ needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(GENU_SANITIZER_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
  add_compile_options(${GENU_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()

# The flags as one string, for `genu info` and the provenance of result files.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _genu_bt)
string(JOIN " " GENU_BUILD_FLAGS ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_genu_bt}} ${GENU_ARCH_FLAGS}
       ${GENU_SANITIZER_FLAGS})
set(GENU_BUILD_FLAGS "${CMAKE_BUILD_TYPE}: ${GENU_BUILD_FLAGS}")
