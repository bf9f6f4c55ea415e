# debrislab_render: off-screen VTK renderer (see docs/RENDERING.md). VTK types stay in src/.
