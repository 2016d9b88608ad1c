from ait.services.decoder.service import Decoder

__all__ = ["Decoder"]
