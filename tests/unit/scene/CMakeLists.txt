# tests/unit/scene
