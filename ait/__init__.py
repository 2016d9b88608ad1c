"""Autonomy Infused Teleoperation rig: the platform shared by all services.

``ait.msgs`` holds the LCM types generated from ``messages/``, ``ait.contract`` the channel
contract, ``ait.runtime`` the hosts that run services in real time or in lockstep, and
``services`` the services themselves.
"""
