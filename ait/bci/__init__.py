"""Intracortical BCI algorithms: the simulated neural population, smoothing, the encoding fit, the
OLE and Kalman decoders and the two-step calibration.

Pure functions and small classes over arrays: no I/O except the decoder file, no clocks, no bus;
randomness comes in as a ``numpy.random.Generator``. The subject, decoder and calibration services
wrap these.
"""
