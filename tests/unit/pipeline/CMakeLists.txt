# tests/unit/pipeline
