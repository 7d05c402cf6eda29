# tests/unit/netsim: delay line on a virtual clock (issue #5).
