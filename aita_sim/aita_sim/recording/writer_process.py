"""The bag writer in a process of its own, so that a run's stepping does not wait for it.

Serialising and writing a recorded step costs about as much as the step itself; on a host
with a core to spare (a single run on two cores) the writer process does it beside the
stepping, as rosbag2's recorder writes from a thread of its own. :class:`WriterProcess` is
the stepping side: it pickles each :class:`~aita_sim.recording.step_batch.StepBatch` and a
thread of its own hands the frames to the writer's stdin, so that the stepping only waits
when the writer is several batches behind. The writer (``python -m
aita_sim.recording.writer_process``) runs a :class:`~aita_sim.recording.batch_writer.BatchWriter`;
it answers its setup once the bag is open and each batch once it is written (a byte each),
and closes the bag when it reads the end, or when the stepping process is gone (its stdin
ends): what was sent is in a readable bag either way.

Frames are pickles with their arrays' bytes beside them (:func:`_frame`); the first holds
the :class:`~aita_sim.recording.batch_writer.WriterSetup`.
"""
from __future__ import annotations

import os
import pickle
import queue
import signal
import subprocess
import sys
import tempfile
import threading
from typing import IO, Any

from aita_sim.recording.batch_writer import BatchWriter, WriterSetup
from aita_sim.recording.step_batch import StepBatch

_LENGTH = 8
_ACK = b"\x01"
# Batches handed over but not yet in the pipe: the stepping blocks beyond this many.
_QUEUE_DEPTH = 4
_IOV_MAX = 1024  # buffers one writev takes (Linux's IOV_MAX)


class RecordingError(RuntimeError):
    """The writer process failed (its last words in the message)."""


class WriterProcess:
    """The stepping side of a writer process: :meth:`write` a batch, :meth:`drain` to wait
    until everything handed over is in the bag, :meth:`close` to end the bag."""

    def __init__(self, setup: WriterSetup) -> None:
        self._stderr = tempfile.TemporaryFile()
        self._process = subprocess.Popen(
            [sys.executable, "-m", "aita_sim.recording.writer_process"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=self._stderr, start_new_session=True)
        # A session of its own: a Ctrl-C at the terminal reaches the run, which closes the bag
        # through this object; the writer is never interrupted halfway through a batch.
        assert self._process.stdin is not None and self._process.stdout is not None
        self._stdin: IO[bytes] = self._process.stdin
        self._stdout: IO[bytes] = self._process.stdout
        self._frames: queue.Queue[list[memoryview] | None] = queue.Queue(_QUEUE_DEPTH)
        self._failure: BaseException | None = None
        self._sent = self._acknowledged = 0
        self._sender = threading.Thread(target=self._send_frames, name="bag-writer-pipe", daemon=True)
        self._sender.start()
        self._put(_frame(setup))
        self._sent = 1  # the writer answers the setup too, once its bag is open

    @property
    def pid(self) -> int:
        """The writer's process id."""
        return self._process.pid

    def write(self, batch: StepBatch) -> None:
        """Hand a batch to the writer (waits only while the writer is far behind)."""
        self._put(_frame(batch))
        self._sent += 1

    def drain(self) -> None:
        """Wait until every batch handed over is written (and the writer's bag is open)."""
        while self._acknowledged < self._sent:
            if not self._stdout.read(1):
                raise self._error("ended early")
            self._acknowledged += 1

    def close(self) -> None:
        """Write what is left, close the bag and wait for the writer to end."""
        self._put(None)
        self._sender.join()
        self.drain()
        code = self._process.wait()
        self._stdout.close()
        if self._failure is not None or code != 0:
            raise self._error(f"exited with {code}")
        self._stderr.close()

    def kill(self) -> None:
        """End the writer at once (after a failure of the run itself)."""
        self._process.kill()
        self._process.wait()
        for stream in (self._stdout, self._stderr):
            stream.close()

    def _put(self, frame: list[memoryview] | None) -> None:
        if self._failure is not None:
            raise self._error("stopped reading")
        self._frames.put(frame)

    def _send_frames(self) -> None:
        try:
            fd = self._stdin.fileno()
            while (frame := self._frames.get()) is not None:
                _write_all(fd, frame)
        except BaseException as error:  # noqa: BLE001 - reported on the stepping side
            self._failure = error
            # Whoever waits to put a frame must not wait for good.
            while not self._frames.empty():
                self._frames.get_nowait()
        finally:
            try:
                self._stdin.close()
            except OSError:
                pass

    def _error(self, what: str) -> RecordingError:
        self._process.wait()
        self._stderr.seek(0)
        lines = self._stderr.read().decode(errors="replace").strip().splitlines()
        return RecordingError(f"the bag writer {what}: {lines[-1] if lines else 'no message'}")


def _write_all(fd: int, pieces: list[memoryview]) -> None:
    """Write the pieces in as few system calls as the pipe takes: the GIL is let go for each
    call and taken back after it, and taking it back waits for the stepping thread to let go
    (up to the interpreter's switch interval, 5 ms), so a write per piece made the frames
    crawl."""
    while pieces:
        written = os.writev(fd, pieces[:_IOV_MAX])
        while pieces and written >= pieces[0].nbytes:
            written -= pieces[0].nbytes
            pieces = pieces[1:]
        if written:
            pieces = [pieces[0][written:], *pieces[1:]]


def _frame(value: Any) -> list[memoryview]:
    """A value's frame: the pickle's length and the pickle, then the number of its buffers
    and each buffer's length and bytes. The arrays' bytes travel as they are (protocol 5's
    out-of-band buffers): the stepping pickles only their shapes, the sending thread copies
    the bytes into the pipe while the stepping goes on."""
    buffers: list[pickle.PickleBuffer] = []
    data = pickle.dumps(value, protocol=5, buffer_callback=buffers.append)
    raws = [buffer.raw() for buffer in buffers]
    head = [len(data).to_bytes(_LENGTH, "little"), data, len(raws).to_bytes(_LENGTH, "little")]
    pieces = [memoryview(piece) for piece in head]
    for raw in raws:
        pieces.append(memoryview(raw.nbytes.to_bytes(_LENGTH, "little")))
        pieces.append(raw)
    return pieces


def _read_exactly(stream: IO[bytes], size: int) -> bytes | None:
    data = stream.read(size)
    return data if len(data) == size else None


def _read_frame(stream: IO[bytes]) -> Any:
    """The next frame's value; None at the end of the stream (or of a frame cut short)."""
    head = _read_exactly(stream, _LENGTH)
    data = head and _read_exactly(stream, int.from_bytes(head, "little"))
    count = data and _read_exactly(stream, _LENGTH)
    if data is None or count is None:
        return None
    buffers = []
    for _ in range(int.from_bytes(count, "little")):
        size = _read_exactly(stream, _LENGTH)
        raw = size and _read_exactly(stream, int.from_bytes(size, "little"))
        if raw is None:
            return None
        buffers.append(bytearray(raw))  # writable, as the arrays were
    return pickle.loads(data, buffers=buffers)


def main() -> int:
    """The writer: batches from stdin into the bag, a byte on stdout for each."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    setup = _read_frame(stdin)
    if setup is None:
        return 0
    with BatchWriter(setup) as writer:
        stdout.write(_ACK)
        stdout.flush()
        while (batch := _read_frame(stdin)) is not None:
            writer.write(batch)
            stdout.write(_ACK)
            stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
