# tests/unit/mesh
