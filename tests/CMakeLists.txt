# GoogleTest suites, mirroring the source tree: tests/engine/ligament_test.cc tests engine/ligament.cc.
include(GoogleTest)

# genu_test(NAME SOURCES... LIBS lib...): one test executable, its cases registered with ctest.
function(genu_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GENU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GENU_PYTHON="${GENU_PYTHON}"
    GENU_BINARY="$<TARGET_FILE:genu>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

add_subdirectory(engine)
add_subdirectory(import)
add_subdirectory(results)
add_subdirectory(sweep)
add_subdirectory(calibrate)
add_subdirectory(cli)

# The CI benchmark step's comparison (benchmarks/ci.py) on results files the test writes.
add_test(NAME BenchmarkCi.ComparisonFailsOnlyBeyondItsThreshold
         COMMAND ${GENU_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/ci_test.py)
set_tests_properties(BenchmarkCi.ComparisonFailsOnlyBeyondItsThreshold PROPERTIES LABELS cli)

# Every mutation of the catalogue still applies to the source (an edit to a mutated line must
# carry its catalogue entry along; CI's rotating sample would otherwise fail late).
add_test(NAME MutationCatalogue.EveryFindTextOccursExactlyOnce
         COMMAND ${GENU_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutation/run.py --check)
set_tests_properties(MutationCatalogue.EveryFindTextOccursExactlyOnce PROPERTIES LABELS cli)

# The tree's layering matches docs/architecture.md's component table (engine/ includes nothing
# of model building).
add_test(NAME Architecture.IncludesMatchTheDocumentedLayers
         COMMAND ${GENU_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/architecture_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Architecture.IncludesMatchTheDocumentedLayers PROPERTIES LABELS cli)
