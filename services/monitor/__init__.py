from services.monitor.service import Monitor

__all__ = ["Monitor"]
