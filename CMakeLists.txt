# genu: forward-dynamics simulation of the implanted knee.
cmake_minimum_required(VERSION 3.25)
# C is enabled because CMake's FindHDF5 needs it.
project(genu VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GENU_NATIVE "Optimise for this machine's CPU (-march=native) instead of the AVX2 baseline" OFF)
option(GENU_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GENU_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GENU_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(GENU_VECTORIZE_REPORT "Print the compiler's vectorizer report for the contact kernel" OFF)
option(GENU_FUZZ "Build the libFuzzer targets of fuzz/ (clang, with ASan and UBSan; fuzz/run.sh)" OFF)

include(cmake/GenuFlags.cmake)
include(cmake/GenuDependencies.cmake)
include(cmake/GenuEmbed.cmake)

# Everything includes from the repository root: #include "engine/ligament.h".
include_directories(${PROJECT_SOURCE_DIR})

# The project's own definitions (subjects, implants, activities) are compiled into genu.
file(GLOB_RECURSE GENU_DATA_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/*.toml)
# Not the validation run files: they read the measured data next to the repository
# (../shared/data) through paths relative to themselves, so they only work from disk.
list(FILTER GENU_DATA_FILES EXCLUDE REGEX "/data/validation/")

add_subdirectory(engine)
add_subdirectory(infra)
add_subdirectory(model)
add_subdirectory(import)
add_subdirectory(results)
add_subdirectory(sweep)
add_subdirectory(calibrate)
add_subdirectory(cli)

if(GENU_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GENU_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(GENU_FUZZ)
  add_subdirectory(fuzz)
endif()
