"""MAVLink 2 framing over datagrams: each datagram holds whole frames, so parsing starts afresh
with each one; garbage, bad CRCs, truncated frames and unknown ids are counted and dropped, and so
are frames that fail the signing check when the link signs."""

from __future__ import annotations

from collections import Counter

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.signing import ACCEPTED, SIGNATURE_LEN, SIGNED, Signing

MAGIC_V2 = 0xFD
HEADER_V2 = 10  # magic, len, incompat, compat, seq, sysid, compid, msgid (3)


class DatagramDecoder:
    """Decodes datagrams into messages; `counters` says what was dropped.

    With `wanted` (message ids), a datagram that is exactly one MAVLink 2 frame of another id
    is skipped from its header alone, without decoding the payload: a client that needs a few
    messages out of a busy stream saves most of the parsing.
    """

    def __init__(
        self, wanted: frozenset[int] | None = None, signing: Signing | None = None
    ) -> None:
        self._parser = self._new_parser()
        self.counters: Counter[str] = Counter()
        self.wanted = wanted
        self.signing = signing

    @staticmethod
    def _new_parser() -> mavlink.MAVLink:
        parser = mavlink.MAVLink(None)
        parser.robust_parsing = True
        return parser

    def decode(self, data: bytes) -> list[mavlink.MAVLink_message]:
        """The valid messages in one datagram (or stream chunk, with `feed`)."""
        wanted = self.wanted
        if wanted is not None and len(data) > HEADER_V2 + 2 and data[0] == MAGIC_V2:
            frame_len = HEADER_V2 + data[1] + 2 + (SIGNATURE_LEN if data[2] & SIGNED else 0)
            msg_id = data[7] | data[8] << 8 | data[9] << 16
            if frame_len == len(data) and msg_id not in wanted:
                self.counters["skipped_unwanted"] += 1
                return []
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
            elif self.signing is None or self.verified(msg):
                out.append(msg)
        return out

    def verified(self, msg: mavlink.MAVLink_message) -> bool:
        """The signing check of `msg`, counted (MAVLink 2 signing, `signing.Signing`)."""
        verdict = self.signing.check(msg)
        self.counters[verdict] += 1
        return verdict in ACCEPTED
