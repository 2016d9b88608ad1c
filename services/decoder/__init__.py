from services.decoder.service import Decoder

__all__ = ["Decoder"]
