from services.subject.service import Subject

__all__ = ["Subject"]
