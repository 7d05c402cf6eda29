# tests/unit/tissue: the mass-point tissue model (server/tissue).
hvss_add_test(NAME tissue_test
  SOURCES constraint_test.cc model_test.cc integrator_test.cc calibration_test.cc
    solver_test.cc preconditioner_test.cc corotational_test.cc region_sleeping_test.cc
    sparse_factor_test.cc step_budget_test.cc
  LIBS hvss_tissue
  LABELS unit)

# The calibration measured on the scene meshes (loads them: hvss_mesh).
hvss_add_test(NAME effective_modulus_test
  SOURCES effective_modulus_test.cc
  LIBS hvss_tissue hvss_mesh
  LABELS unit)
