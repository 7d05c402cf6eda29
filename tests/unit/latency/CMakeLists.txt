# tests/unit/latency: closed loop under injected latency (issue #5).
