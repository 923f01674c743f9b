"""Publisher pinning: only the run's own processes are heard.

DDS Security is not in these wheels, and rclpy's message info carries no publisher identity,
so the run authenticates its messages itself. The launcher writes a random key to the run
folder (``run.key``, mode 0600, deleted when the run ends); every node of the run reads it
next to its ``config.yaml``. Every message of an ``aita_msgs`` topic carries a 32-byte seal
right after its ``step`` (CDR offsets 8..40): a nonce (8 random bytes per publisher, then an
8-byte counter) and a keyed BLAKE2b MAC over the topic name, the nonce and every other byte
of the message. A receiver drops and counts a message whose MAC does not check (forged or
altered), or whose nonce it has seen before from that publisher (a replayed copy of a real
message; a publisher's counter only grows, and DDS delivers one writer's samples in order).
Service calls (the nest's report) are sealed the same way over the serialised request and
reply with the seal zeroed.

What it protects against: any process on the run's domain that cannot read the run folder
(another user, another container, a stray node set) publishing or replaying messages, or
answering the nest's service. What it does not: a process of the same user, which can read
the key (or ptrace the nodes); flooding, which can still delay a step (the lock step resends
and times out, see ``ros.resend_s``); and reading: messages are authenticated, not encrypted.
"""
from __future__ import annotations

import hashlib
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

KEY_FILE = "run.key"
KEY_BYTES = 32
# Where the seal sits in a sealed message's CDR bytes: after the 4-byte encapsulation header
# and the uint32 step.
SEAL_START = 8
NONCE_BYTES = 16
MAC_BYTES = 16
SEAL_END = SEAL_START + NONCE_BYTES + MAC_BYTES
_COUNTER = struct.Struct("<Q")
ZERO_SEAL = bytes(NONCE_BYTES + MAC_BYTES)


class SealError(Exception):
    """The run's key is missing or unreadable (a node started outside ``aita run``)."""


def create_run_key(folder: Path) -> Path:
    """Write a new random key into a run folder, readable by its owner only."""
    path = Path(folder) / KEY_FILE
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as handle:
        handle.write(os.urandom(KEY_BYTES))
    return path


def load_run_key(config_file: str | Path) -> bytes:
    """The key of the run whose ``config.yaml`` is ``config_file`` (raises :class:`SealError`)."""
    path = Path(config_file).parent / KEY_FILE
    try:
        key = path.read_bytes()
    except OSError as error:
        raise SealError(f"no run key at {path} ({error.strerror}): start the node set with 'aita run'") from None
    if len(key) != KEY_BYTES:
        raise SealError(f"{path} is not a run key ({len(key)} bytes, expected {KEY_BYTES})")
    return key


def _mac(key: bytes, name: str, data: bytes | bytearray | memoryview) -> bytes:
    view = memoryview(data)
    mac = hashlib.blake2b(name.encode(), digest_size=MAC_BYTES, key=key, person=b"aita-seal")
    mac.update(view[:SEAL_START + NONCE_BYTES])
    mac.update(view[SEAL_END:])
    return mac.digest()


@dataclass
class Sealer:
    """Seals what one publisher (or one service client or server) sends."""

    key: bytes
    prefix: bytes = field(default_factory=lambda: os.urandom(NONCE_BYTES - _COUNTER.size))
    counter: int = 0

    def nonce(self) -> bytes:
        """The next nonce: this sender's prefix and a counter that only grows."""
        self.counter += 1
        return self.prefix + _COUNTER.pack(self.counter)

    def seal(self, topic: str, data: bytes) -> bytes:
        """A serialised message (seal zeroed) with its seal written in."""
        if len(data) < SEAL_END:
            raise ValueError(f"a message of {len(data)} bytes has no seal field")
        out = bytearray(data)
        if len(out) % 4:
            # The middleware pads a payload to whole 4-byte words on the way (and marks it in
            # the encapsulation header): sealed as sent, or the receiver's MAC would differ.
            out += bytes(4 - len(out) % 4)
        out[SEAL_START:SEAL_START + NONCE_BYTES] = self.nonce()
        out[SEAL_START + NONCE_BYTES:SEAL_END] = _mac(self.key, topic, out)
        return bytes(out)

    def seal_message(self, name: str, msg: Any) -> Any:
        """Fill a service request's or reply's ``seal`` field: the nonce, then the MAC over the
        service name, the nonce and the message's other fields."""
        nonce = self.nonce()
        msg.seal = _array(nonce + _message_mac(self.key, name, nonce, msg))
        return msg


@dataclass
class Opener:
    """Checks the seals of what one receiver hears, and remembers each sender's last counter."""

    key: bytes
    last: dict[bytes, int] = field(default_factory=dict)

    def problem(self, topic: str, data: bytes) -> str | None:
        """None when ``data`` is a sealed message of the run on ``topic``, heard for the first
        time; else why it is not."""
        if len(data) < SEAL_END:
            return "no seal: message too short"
        mac = bytes(data[SEAL_START + NONCE_BYTES:SEAL_END])
        if not _equal(mac, _mac(self.key, topic, data)):
            return "seal does not check: not from this run"
        return self._fresh(bytes(data[SEAL_START:SEAL_START + NONCE_BYTES]))

    def message_problem(self, name: str, msg: Any) -> str | None:
        """Like :meth:`problem`, for a service request or reply (its ``seal`` field)."""
        seal = bytes(msg.seal)
        if len(seal) != NONCE_BYTES + MAC_BYTES:
            return "no seal"
        nonce = seal[:NONCE_BYTES]
        if not _equal(seal[NONCE_BYTES:], _message_mac(self.key, name, nonce, msg)):
            return "seal does not check: not from this run"
        return self._fresh(nonce)

    def _fresh(self, nonce: bytes) -> str | None:
        prefix, counter = nonce[:-_COUNTER.size], _COUNTER.unpack(nonce[-_COUNTER.size:])[0]
        if counter <= self.last.get(prefix, 0):
            return "replayed: this sender's message was heard before"
        self.last[prefix] = counter
        return None


def unsealed(data: bytes) -> bytes:
    """A sealed message with its seal zeroed (what bags keep: the same bytes in both engines)."""
    return data[:SEAL_START] + ZERO_SEAL + data[SEAL_END:]


def _array(data: bytes) -> Any:
    """A uint8[32] field's value (the generated classes keep fixed arrays as numpy)."""
    import numpy as np

    return np.frombuffer(data, np.uint8).copy()


def _equal(a: bytes, b: bytes) -> bool:
    import hmac

    return hmac.compare_digest(a, b)


def _message_mac(key: bytes, name: str, nonce: bytes, msg: Any) -> bytes:
    # Over the fields, not the CDR bytes: a serialised message ends in alignment padding the
    # serialiser leaves uninitialised, so serialising one message twice can differ.
    mac = hashlib.blake2b(name.encode(), digest_size=MAC_BYTES, key=key, person=b"aita-seal")
    mac.update(nonce)
    for field_name in msg.get_fields_and_field_types():
        if field_name != "seal":
            mac.update(field_name.encode() + b"=" + _field_bytes(getattr(msg, field_name)) + b";")
    return mac.digest()


def _field_bytes(value: Any) -> bytes:
    """One field's value, the same on both sides whatever Python type holds it."""
    import numpy as np

    if isinstance(value, np.ndarray):
        return value.tobytes()
    if isinstance(value, (bool, np.bool_)):
        return b"T" if value else b"F"
    if isinstance(value, (int, np.integer)):
        return str(int(value)).encode()
    if isinstance(value, (float, np.floating)):
        return repr(float(value)).encode()
    return repr(value).encode()
