cmake_minimum_required(VERSION 3.25)
# C is needed because Debian's VTK config calls find_package(MPI COMPONENTS C).
project(debrislab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DEBRISLAB_TESTS "Build the Catch2 test suite" ON)
option(DEBRISLAB_WERROR "Treat compiler warnings as errors" OFF)
option(DEBRISLAB_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(DEBRISLAB_BENCH "Build the benchmarks in bench/" ON)

# Every target gets the same warnings and floating-point rules through this interface library.
add_library(debrislab_options INTERFACE)
target_compile_options(debrislab_options INTERFACE -Wall -Wextra -Wpedantic
  # Determinism: forbid the compiler from fusing a*b+c into an FMA. Whether it fuses depends on the
  # optimisation level, the target and the inlining context, so the same source could round differently
  # in two builds (or two call sites) and the run file would no longer be bitwise reproducible.
  -ffp-contract=off
  # No errno from the math functions (nothing reads it) and no floating-point traps (none is enabled): then
  # std::sqrt is one instruction and the contact loops, which compute both sides of a choice, vectorise.
  # Neither changes a result.
  -fno-math-errno -fno-trapping-math)
if(DEBRISLAB_WERROR)
  target_compile_options(debrislab_options INTERFACE -Werror)
endif()
if(DEBRISLAB_SANITIZE)
  target_compile_options(debrislab_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined
    # GCC 12 reports false maybe-uninitialized warnings inside libstdc++ (std::regex) when the sanitizers
    # instrument the code; the warning stays on in every other build.
    -Wno-maybe-uninitialized)
  target_link_options(debrislab_options INTERFACE -fsanitize=address,undefined)
endif()

# The code version baked into run files and --version: the git revision, or "unknown" outside a clone.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} OUTPUT_VARIABLE DEBRISLAB_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DEBRISLAB_GIT_REVISION)
  set(DEBRISLAB_GIT_REVISION "unknown")
endif()
set(DEBRISLAB_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# The shared folder beside the source tree: the peers' start states and meshes that the peer tests and the
# benchmarks read. Override with -DDEBRISLAB_SHARED_DIR=... where it lies elsewhere.
set(DEBRISLAB_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "the shared folder with peers/")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(report)
add_subdirectory(app)

# cmake --install BUILD [--prefix PREFIX]: the executable in PREFIX/bin, the shipped scenes (with their
# gradation curves, meshes and data files) in PREFIX/share/debrislab/scenes, where the installed executable
# finds them (sim/lab/src/shipped_data.cpp), and the documentation in PREFIX/share/doc/debrislab.
include(GNUInstallDirs)
install(TARGETS debrislab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/debrislab/scenes)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(DEBRISLAB_BENCH)
  add_subdirectory(bench)
endif()

if(DEBRISLAB_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
