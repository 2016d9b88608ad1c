from services.teleop.service import Teleop

__all__ = ["Teleop"]
