from services.servo.service import Servo

__all__ = ["Servo"]
