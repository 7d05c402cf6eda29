# tests/unit/mesh: hvss_mesh readers, validation, boundary surface, writer.
hvss_add_test(NAME mesh_test
  SOURCES
    boundary_surface_test.cc
    gmsh_reader_test.cc
    mesh_validation_test.cc
    pinched_vertices_test.cc
    robustness_test.cc
    sofa_meshes_test.cc
    tetgen_reader_test.cc
    vtk_reader_test.cc
    vtu_writer_test.cc
  LIBS hvss_mesh
  LABELS unit)
