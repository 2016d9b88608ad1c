from services.camera.service import Camera

__all__ = ["Camera"]
