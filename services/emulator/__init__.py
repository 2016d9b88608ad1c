from services.emulator.service import Emulator

__all__ = ["Emulator"]
