# owned by the mesh work: hvss_mesh library (loaders, validation, boundary surface)
