# common/netsim: the deterministic delay line of issue #5 (latency, jitter, loss, reordering,
# trace replay) used in-process and by hvss-relay. Owned by the #5 work.
