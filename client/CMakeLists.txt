# client: device back-ends and the 1 kHz servo loop arrive with issue #4
