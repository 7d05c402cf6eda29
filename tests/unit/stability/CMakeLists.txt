# tests/unit/stability: client stability under latency (issue #5): watchdog, passivity guard.
