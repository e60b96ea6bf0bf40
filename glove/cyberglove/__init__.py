"""The CyberGlove II: its serial protocol, the pyserial driver and a pty emulator for tests.

``python -m glove.cyberglove.emulator`` serves an emulated glove on a pseudo-terminal.
"""

from glove.cyberglove.driver import CyberGloveII
from glove.cyberglove.protocol import ErrorReply, RawRecord, RecordParser

__all__ = ["CyberGloveII", "ErrorReply", "RawRecord", "RecordParser"]
