"""MAVLink 2 framing over datagrams: each datagram holds whole frames, so parsing starts afresh
with each one; garbage, bad CRCs, truncated frames and unknown ids are counted and dropped."""

from __future__ import annotations

from collections import Counter

from pymavlink.dialects.v20 import ardupilotmega as mavlink


class DatagramDecoder:
    """Decodes datagrams into messages; `counters` says what was dropped."""

    def __init__(self) -> None:
        self._parser = self._new_parser()
        self.counters: Counter[str] = Counter()

    @staticmethod
    def _new_parser() -> mavlink.MAVLink:
        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        return parser

    def decode(self, data: bytes) -> list[mavlink.MAVLink_message]:
        """The valid messages in one datagram (or stream chunk, with `feed`)."""
        parser = self._parser
        if len(parser.buf) > parser.buf_index:
            # What the previous datagram left unfinished was a truncated frame.
            self.counters["bad_frames"] += 1
        parser.buf = bytearray()
        parser.buf_index = 0
        parser.expected_length = mavlink.HEADER_LEN_V1 + 2
        parser.have_prefix_error = False
        return self.feed(data)

    def feed(self, data: bytes) -> list[mavlink.MAVLink_message]:
        """Messages completed by `data`, keeping partial frames for the next call (streams)."""
        self.counters["datagrams"] += 1
        try:
            msgs = self._parser.parse_buffer(data) or []
        except Exception:  # any malformed input is counted, never fatal
            self.counters["bad_frames"] += 1
            self._parser = self._new_parser()
            return []
        out = []
        for msg in msgs:
            if msg.get_type() == "BAD_DATA":
                self.counters["bad_frames"] += 1
            else:
                out.append(msg)
        return out
