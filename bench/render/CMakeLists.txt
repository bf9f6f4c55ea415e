# Render-speed benchmark (not a test): a 1920x1080 frame of 127,000 spheres, render plus PNG write, and a
# six-frame figure set from a run file. Run: build/<tree>/bench/render/bench_render [--backend egl|osmesa]
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE debrislab_render debrislab_render_synthetic debrislab_lab debrislab_options fmt::fmt)
# The GL forwarders and glxewInit must be in the executable's dynamic symbol table (docs/rendering.md).
set_target_properties(bench_render PROPERTIES ENABLE_EXPORTS ON)
