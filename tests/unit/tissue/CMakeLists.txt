# tests/unit/tissue
