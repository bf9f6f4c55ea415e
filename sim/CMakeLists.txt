# The simulator, five libraries along its seams (README.md says what each holds and may use):
#   debrislab_core     errors, whole-or-absent output files, the checkpoint and gradation vocabularies (headers)
#   debrislab_runfile  the HDF5 run file and its XDMF sidecar; HDF5 is private to it
#   debrislab_engine   the DEM engine and the scene it runs (plain data)
#   debrislab_scene    scene files: TOML (generic and lab scenes), STL walls, LAMMPS data files
#   debrislab_lab      the flume and its fill, the lab run, the run driver (simulate, resume)
add_subdirectory(core)
add_subdirectory(runfile)
add_subdirectory(engine)
add_subdirectory(scene)
add_subdirectory(lab)
