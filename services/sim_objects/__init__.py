"""SIMULATION ONLY: OBJECTS from SIM_TRUTH, for batch runs without the camera and perception.

Its OBJECTS have the same meaning as perception's; assist cannot tell the two apart.
"""

from services.sim_objects.service import SimObjects

__all__ = ["SimObjects"]
