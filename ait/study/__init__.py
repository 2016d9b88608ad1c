"""Studies: the paper's experiments run on the rig with a simulated subject, scored per trial.

:mod:`.runner` composes the services in lockstep per object and mode, :mod:`.realtime` listens to a
running rig, :mod:`.recorder` keeps what the bus said, :mod:`.records` scores trials (pure),
:mod:`.tables` and :mod:`.plots` present them like the paper's tables and Fig. 5, :mod:`.cli` is
``ait study``.
"""
