# Benchmarks: not part of ctest. See bench/README.md for the commands.
add_subdirectory(dem)
add_subdirectory(render)
add_subdirectory(neighbor)
