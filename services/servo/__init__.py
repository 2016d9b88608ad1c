from ait.services.servo.service import Servo

__all__ = ["Servo"]
