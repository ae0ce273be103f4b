"""One configured topic's health: what the link measures, what the pre-flight judges and what the UI shows."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TopicHealth:
    """How one configured topic is doing: rate over the last second, age of its last message, type check."""

    name: str
    type: str
    required: bool
    max_silence: float
    count: int
    rate_hz: float
    age_s: float | None
    publishers: int
    published_types: tuple[str, ...]
    silence_s: float = 0.0
    heard: bool = False
    publisher_nodes: tuple[str, ...] = ()
    message_bytes: int = 0  # size of the last message (CDR), 0 before the first

    @property
    def type_mismatch(self) -> bool:
        """A publisher offers the topic with another message type than the config names."""
        return any(t != self.type for t in self.published_types)

    @property
    def silent(self) -> bool:
        """No message yet, or none for longer than `max_silence` while the conductor watched (after draining)."""
        return not self.heard or self.silence_s > self.max_silence

    @property
    def duplicated(self) -> bool:
        """More than one publisher: two robots (or a robot and a replay) answer on this topic."""
        return self.publishers > 1

    @property
    def ok(self) -> bool:
        """Alive and of the configured type."""
        return not self.type_mismatch and not self.silent and not self.duplicated
