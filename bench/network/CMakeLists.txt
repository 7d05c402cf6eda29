# bench/network: mesh delta bandwidth, round trip beside ddsperf (issue #4).
