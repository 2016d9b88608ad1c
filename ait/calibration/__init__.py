"""The two-step decoder calibration on the simulated rig, as an application: :mod:`.session` runs
its blocks in lockstep (the ``calibration`` experimenter service with the emulator, servo, subject
and decoder) and fits them with :mod:`ait.bci.calibration`; :mod:`.cli` is ``ait calibrate``."""
