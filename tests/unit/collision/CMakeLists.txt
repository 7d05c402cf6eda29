# tests/unit/collision
