# Debian 12 ships Catch2 v2 (single header): one shared main, each TEST_CASE registered with ctest.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(debrislab_catch_main STATIC catch_main.cpp)
target_link_libraries(debrislab_catch_main PUBLIC Catch2::Catch2)
# Helpers shared by the test folders (support/).
target_include_directories(debrislab_catch_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# debrislab_add_test(NAME <name> LABEL <label> SOURCES <files...> LIBS <targets...>)
# One Catch2 executable per folder part; each TEST_CASE becomes a ctest test carrying the folder's label.
function(debrislab_add_test)
  cmake_parse_arguments(T "" "NAME;LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE debrislab_catch_main debrislab_options ${T_LIBS})
  target_compile_definitions(${T_NAME} PRIVATE
    DEBRISLAB_SOURCE_DIR="${DEBRISLAB_SOURCE_DIR}" DEBRISLAB_BINARY_DIR="${CMAKE_BINARY_DIR}"
    DEBRISLAB_SHARED_DIR="${DEBRISLAB_SHARED_DIR}")
  # ctest runs two tests at once on two cores: OpenMP threads that spin while waiting would starve each
  # other, so tests wait passively. A test whose name ctest cannot pass back whole (CMake splits a name at
  # ';') would match no test case and pass without running: `--warn NoTests` fails it instead.
  catch_discover_tests(${T_NAME} EXTRA_ARGS --warn NoTests
    PROPERTIES LABELS ${T_LABEL} ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endfunction()

# debrislab_golden_test(NAME <name> LABEL <label> COMMAND <driver> <its options...> [THRESHOLD <share>]):
# compares what the driver draws with golden/<name>.png (tests/render/README.md). THRESHOLD overrides
# golden_default_threshold (0.005); every override carries a comment saying why.
function(debrislab_golden_test)
  cmake_parse_arguments(G "" "NAME;LABEL;THRESHOLD" "COMMAND" ${ARGN})
  set(arguments ${G_COMMAND} --golden ${DEBRISLAB_SOURCE_DIR}/golden/${G_NAME}.png
    --output ${CMAKE_BINARY_DIR}/Testing/Temporary/golden)
  if(G_THRESHOLD)
    list(APPEND arguments --threshold ${G_THRESHOLD})
  endif()
  add_test(NAME golden_${G_NAME} COMMAND ${arguments})
  set_tests_properties(golden_${G_NAME} PROPERTIES LABELS "${G_LABEL};golden")
endfunction()

add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(app)

# Every source follows the one .clang-format (Debian's clang-format 14, installed by tools/install-deps.sh).
find_program(CLANG_FORMAT clang-format REQUIRED)
add_test(NAME "every source follows .clang-format"
  COMMAND sh -c "find app sim render report tests bench \\( -name '*.cpp' -o -name '*.hpp' \\) -print0 | xargs -0 '${CLANG_FORMAT}' --dry-run --Werror"
  WORKING_DIRECTORY ${DEBRISLAB_SOURCE_DIR})
set_tests_properties("every source follows .clang-format" PROPERTIES LABELS format)
