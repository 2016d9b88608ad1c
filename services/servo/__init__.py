from services.servo.service import Servo, StandbyServo

__all__ = ["Servo", "StandbyServo"]
