from services.calibration.service import Calibration

__all__ = ["Calibration"]
