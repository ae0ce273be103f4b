"""Crash recovery of trial bags: find bags never closed, rebuild them from their complete MCAP chunks.

A bag the conductor did not close has no metadata.yaml and an MCAP file without summary and footer. The
original directory is renamed `<bag>.broken` (kept as evidence) and a proper bag is written in its place from
every record the `mcap` stream reader can read before the cut (only whole chunks, so at most the last flush
period is lost; zstd-compressed chunks are read like plain ones, and the rebuilt bag is compressed as new bags
are). Each chunk's CRC-32 is checked (the recorder writes them): a damaged chunk is skipped and counted
(`RecoveredBag.corrupt_chunks`, the `bag_recovered` event, the bag's `recovered_corrupt_chunks`), never copied
into the rebuilt bag. Its custom data comes back from the `recording_started` annotation at the start of the bag.
The bag's trial, if the database knows it and it was still recording, is marked `interrupted` (a trial that had
ended keeps its detected outcome for the operator to confirm). The rebuilt bag carries its outcome like a closed
one: the outcome the database already holds, else the one its own `outcome` event gives, else `interrupted`, in
its custom data, and as a final `outcome` event when the outcome is settled (a trial awaiting its outcome gets it
in the custom data when the operator enters it, `recorder.stamp_closed_bag`).
"""

from __future__ import annotations

import json
import shutil
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Message, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.rosbag2.metadata import parse_qos
from zstandard import ZstdError

from analysis.outcomes import INTERRUPTED, custom_data_of, outcome_record
from conductor.run.bag_writer import FlushingWriter, typestore
from conductor.run.recorder import EVENTS_TOPIC, EVENTS_TYPE, encode_string, write_cause
from i3sa_errors import I3saError
from i3sa_records.event_kinds import EventKind
from i3sa_records.events import StoredEvent, message_events
from i3sa_records.states import TrialState

MCAP_MAGIC = b"\x89MCAP0\r\n"
BROKEN_SUFFIX = ".broken"


@dataclass(frozen=True)
class RecoveredBag:
    """One rebuilt bag: where it is, where the original went, and what it holds."""

    path: Path
    broken_path: Path
    counts: dict[str, int]
    end_ns: int
    truncated: bool
    trial_id: int | None = None
    corrupt_chunks: int = 0


def _mcap_file(bag: Path) -> Path | None:
    files = sorted(bag.glob("*.mcap"))
    return files[0] if files else None


def is_unclosed(bag: Path) -> bool:
    """A bag directory without metadata.yaml, or whose MCAP file does not end with the MCAP magic."""
    if not (bag / "metadata.yaml").is_file():
        return True
    mcap_file = _mcap_file(bag)
    if mcap_file is None:
        return False
    with mcap_file.open("rb") as fh:
        fh.seek(0, 2)
        if fh.tell() < len(MCAP_MAGIC) * 2:
            return True
        fh.seek(-len(MCAP_MAGIC), 2)
        return fh.read() != MCAP_MAGIC


def find_unclosed_bags(data_dir: Path) -> list[Path]:
    """Trial bag directories (`sessions/*/*/*`) left unclosed, plus half-done recoveries, oldest path first."""
    root = Path(data_dir) / "sessions"
    found = []
    for bag in sorted(root.glob("*/*/*")):
        if not bag.is_dir():
            continue
        if bag.name.endswith(BROKEN_SUFFIX):
            target = bag.with_name(bag.name.removesuffix(BROKEN_SUFFIX))
            if not (target / "metadata.yaml").is_file() and target not in found:
                found.append(target)
        elif _mcap_file(bag) is not None and is_unclosed(bag) and bag not in found:
            found.append(bag)
    return sorted(found)


@dataclass
class CompleteRecords:
    """What an MCAP file holds in whole, undamaged records."""

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    messages: list[Message]
    truncated: bool = True
    corrupt_chunks: int = 0


def read_complete_records(mcap_file: Path) -> tuple[dict[int, Schema], dict[int, Channel], list[Message], bool]:
    """Schemas, channels and messages of every complete, undamaged record; the flag says whether the file was cut."""
    found = scan_records(mcap_file)
    return found.schemas, found.channels, found.messages, found.truncated


def scan_records(mcap_file: Path) -> CompleteRecords:
    """Every complete record, chunk by chunk; a chunk whose CRC or contents do not check is skipped and counted."""
    found = CompleteRecords({}, {}, [])
    with mcap_file.open("rb") as fh:
        try:
            for record in StreamReader(fh, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    try:
                        inner = breakup_chunk(record, validate_crc=True)
                    except (McapError, ZstdError, EOFError, struct.error, ValueError, UnicodeDecodeError):
                        found.corrupt_chunks += 1
                        continue
                    for item in inner:
                        _keep(found, item)
                else:
                    _keep(found, record)
        except (McapError, EOFError, struct.error, ValueError, UnicodeDecodeError):
            found.truncated = True
    return found


def _keep(found: CompleteRecords, record) -> None:
    if isinstance(record, Schema):
        found.schemas[record.id] = record
    elif isinstance(record, Channel):
        found.channels[record.id] = record
    elif isinstance(record, Message):
        found.messages.append(record)
    elif isinstance(record, Footer):
        found.truncated = False


def _annotations(channels: dict[int, Channel], messages: list[Message]) -> list[StoredEvent]:
    """The events on /i3sa/events (read by `i3sa_records.events`), in order."""
    events = {cid for cid, ch in channels.items() if ch.topic == EVENTS_TOPIC}
    store = typestore()
    return message_events(store.deserialize_cdr(m.data, EVENTS_TYPE).data for m in messages
                          if m.channel_id in events)


def _custom_data(annotations: list[StoredEvent]) -> dict[str, str]:
    """The custom data saved in the bag's first `recording_started` annotation."""
    for event in annotations:
        if event.is_(EventKind.RECORDING_STARTED):
            return {str(k): str(v) for k, v in event.payload.get("custom_data", {}).items()}
    return {}


def _outcome_fields(payload: Mapping[str, object]) -> dict[str, object]:
    keys = ("outcome", "detected_outcome", "invalid_reason", "reason", "notes", "tipping_time")
    return {key: payload.get(key) for key in keys}


class RecoveryError(OSError, I3saError):
    """An unclosed bag could not be rebuilt (a full or failing disk); the original was left as it was."""


def recover_bag(bag: Path, final: dict | None = None, settled: bool = True) -> RecoveredBag:
    """Rebuild one unclosed bag in place (the original is kept as `<bag>.broken`).

    A write error while rebuilding (disk full) removes the half-written copy, puts the original back where it
    was, and raises `RecoveryError` saying so: the next start tries again.

    `final` is the trial's outcome record if the caller knows it (the database); otherwise the bag's own last
    `outcome` event, else `interrupted`. It goes into the custom data, and as a final `outcome` event when
    `settled` and the bag has none yet.
    """
    bag = Path(bag)
    broken = bag.with_name(bag.name + BROKEN_SUFFIX)
    if broken.exists():
        if bag.exists():
            shutil.rmtree(bag)
    else:
        bag.rename(broken)
    mcap_file = _mcap_file(broken)
    if mcap_file is None:
        raise FileNotFoundError(f"{broken}: no .mcap file to recover")
    try:
        return _rebuild(bag, broken, scan_records(mcap_file), final, settled)
    except OSError as exc:
        if bag.exists():
            shutil.rmtree(bag, ignore_errors=True)
        if not bag.exists():
            broken.rename(bag)
        raise RecoveryError(f"cannot recover the unfinished recording {bag}: {write_cause(exc)} ({exc}); it is "
                            "kept as it was and will be recovered at the next start - free some space first") \
            from exc


def _rebuild(bag: Path, broken: Path, found: CompleteRecords, final: dict | None, settled: bool) -> RecoveredBag:
    """Write the complete records of `broken` as a new bag at `bag`, with its outcome (see `recover_bag`)."""
    schemas, channels, messages = found.schemas, found.channels, found.messages
    annotations = _annotations(channels, messages)
    own = [a for a in annotations if a.is_(EventKind.OUTCOME)]
    if final is None:
        final = _outcome_fields(own[-1].payload) if own else outcome_record(INTERRUPTED, None, "", "", None)
    store = typestore()
    writer = FlushingWriter(bag)
    for key, value in {**_custom_data(annotations), **custom_data_of(final)}.items():
        writer.set_custom_data(key, value)
    writer.set_custom_data("recovered_from", str(broken))
    writer.set_custom_data("recovered_corrupt_chunks", str(found.corrupt_chunks))
    writer.open()
    connections = {}
    for cid, channel in sorted(channels.items()):
        msgtype = schemas[channel.schema_id].name if channel.schema_id in schemas else ""
        if msgtype not in store.types:
            continue
        qos = parse_qos(channel.metadata.get("offered_qos_profiles", "")) if channel.metadata.get(
            "offered_qos_profiles") else []
        connections[cid] = writer.add_connection(channel.topic, msgtype, typestore=store, offered_qos_profiles=qos)
    counts: dict[str, int] = {ch.topic: 0 for ch in channels.values()}
    end_ns = 0
    for message in messages:
        connection = connections.get(message.channel_id)
        if connection is not None:
            writer.write(connection, message.log_time, message.data)
            counts[connection.topic] += 1
            end_ns = max(end_ns, message.log_time)
    if settled and not own:
        events = next((c for c in connections.values() if c.topic == EVENTS_TOPIC), None)
        if events is None:
            events = writer.add_connection(EVENTS_TOPIC, EVENTS_TYPE, typestore=store)
        payload = json.dumps({"kind": EventKind.OUTCOME.value, "recovered": True, **final}, sort_keys=True, default=str)
        writer.write(events, end_ns + 1, encode_string(payload))
        counts[EVENTS_TOPIC] = counts.get(EVENTS_TOPIC, 0) + 1
    writer.close()
    return RecoveredBag(bag, broken, counts, end_ns, found.truncated, corrupt_chunks=found.corrupt_chunks)


def _database_outcome(trial) -> tuple[dict | None, bool]:
    """(outcome record, settled) a recovered bag gets from its trial's row (module docstring)."""
    if trial is None:
        return None, True
    if trial.outcome:
        return outcome_record(trial.outcome, trial.detected_outcome, trial.invalid_reason, trial.notes, None), True
    if trial.state == TrialState.RECORDING:
        return outcome_record(INTERRUPTED, trial.detected_outcome or INTERRUPTED, "", "", None), True
    return outcome_record(INTERRUPTED, trial.detected_outcome, "", "", None), False


def recover_all(data_dir: Path, store=None) -> list[RecoveredBag]:
    """Recover every unclosed bag under `data_dir`; with a `db.store.Store`, mark their trials interrupted."""
    results = []
    for bag in find_unclosed_bags(data_dir):
        trial = store.find_trial_by_bag(str(bag)) if store is not None else None
        final, settled = _database_outcome(trial)
        result = recover_bag(bag, final, settled)
        if trial is not None:
            result = RecoveredBag(**{**result.__dict__, "trial_id": trial.id})
            if trial.outcome is None and trial.state == TrialState.RECORDING:
                store.update_trial(trial.id, state=TrialState.OUTCOME.value, outcome=INTERRUPTED,
                                   detected_outcome=trial.detected_outcome or INTERRUPTED)
            store.add_event(trial.session_id, EventKind.BAG_RECOVERED.value, {
                "bag": str(bag), "broken": str(result.broken_path), "counts": result.counts,
                "truncated": result.truncated, "corrupt_chunks": result.corrupt_chunks}, trial_id=trial.id)
        results.append(result)
    return results
