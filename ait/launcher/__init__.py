"""The rig's services as local processes, started from the ``compose.yaml`` that Docker uses.

``compose`` reads the file, ``supervisor`` runs the processes, ``cli`` is ``ait rig``.
"""
