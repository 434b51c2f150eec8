"""What every stream decoder shares: its counters and the resynchronisation bookkeeping."""

from dataclasses import asdict, dataclass


@dataclass
class DecoderStats:
    """Counters of an incremental decoder.

    ``records``: valid records decoded; ``dropped_bytes``: bytes thrown away while looking for
    the next valid frame; ``resyncs``: times the decoder lost frame phase and found it again
    (one per run of garbage, however long); ``errors``: device error replies and records that
    were framed correctly but carried invalid content; ``dropped_frames``: frames known to be
    lost (sequence-counter gaps on CAN, incomplete multi-frame records).
    """

    records: int = 0
    dropped_bytes: int = 0
    resyncs: int = 0
    errors: int = 0
    dropped_frames: int = 0

    def as_dict(self) -> dict:
        """Return the counters as a plain dict."""
        return asdict(self)

    def add(self, other: 'DecoderStats') -> None:
        """Add ``other``'s counters to these (used across reconnects)."""
        for key, value in asdict(other).items():
            setattr(self, key, getattr(self, key) + value)


class ResyncTracker:
    """Count one resync per run of dropped bytes, however many bytes it spans."""

    def __init__(self, stats: 'DecoderStats') -> None:
        self.stats = stats
        self._in_garbage = False

    def drop(self, n: int) -> None:
        """Record ``n`` dropped bytes."""
        if n <= 0:
            return
        self.stats.dropped_bytes += n
        if not self._in_garbage:
            self._in_garbage = True
            self.stats.resyncs += 1

    def good(self) -> None:
        """Record a valid frame: the next dropped byte starts a new resync."""
        self._in_garbage = False


class SequenceTracker:
    """Count frames lost from gaps in a modulo-``modulo`` sequence counter."""

    def __init__(self, stats: 'DecoderStats', modulo: int = 256) -> None:
        self.stats = stats
        self.modulo = modulo
        self._last = None

    def see(self, seq: int) -> int:
        """Record sequence number ``seq``; return how many frames were skipped before it."""
        lost = 0
        if self._last is not None:
            lost = (seq - self._last - 1) % self.modulo
            self.stats.dropped_frames += lost
        self._last = seq
        return lost

    def reset(self) -> None:
        """Forget the last sequence number (after a reconnect)."""
        self._last = None
