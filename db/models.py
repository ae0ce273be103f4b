"""The SQLAlchemy ORM models: robots, sessions, trials, events, analysis runs and their results.

Times are timezone-aware UTC. JSON-ish payloads are stored as text so that SQLite and PostgreSQL behave alike.
"""

from __future__ import annotations

from datetime import datetime, timezone

from sqlalchemy import DateTime, Float, ForeignKey, Index, Integer, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship


def utcnow() -> datetime:
    """The current time, UTC, timezone-aware."""
    return datetime.now(timezone.utc)


class Base(DeclarativeBase):
    """Declarative base of every table."""


class Robot(Base):
    """A robot config as it was when a session used it: name, snapshot of the YAML text and its hash."""

    __tablename__ = "robots"
    __table_args__ = (UniqueConstraint("name", "config_hash", name="uq_robots_name_hash"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(128))
    config_hash: Mapped[str] = mapped_column(String(64))
    config_snapshot: Mapped[str] = mapped_column(Text)
    config_path: Mapped[str] = mapped_column(Text, default="")
    leg_length: Mapped[float] = mapped_column(Float)
    mass: Mapped[float] = mapped_column(Float)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)

    sessions: Mapped[list[Session]] = relationship(back_populates="robot")


class Session(Base):
    """One run of the protocol on one robot by one operator."""

    __tablename__ = "sessions"

    id: Mapped[str] = mapped_column(String(40), primary_key=True)
    robot_id: Mapped[int] = mapped_column(ForeignKey("robots.id", ondelete="RESTRICT"), index=True)
    operator: Mapped[str] = mapped_column(String(128))
    controller_name: Mapped[str] = mapped_column(String(128), default="")
    controller_version: Mapped[str] = mapped_column(String(64), default="")
    notes: Mapped[str] = mapped_column(Text, default="")
    state: Mapped[str] = mapped_column(String(16), default="active")
    protocol: Mapped[str] = mapped_column(Text, default="{}")
    started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    ended_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    highest_ratio: Mapped[float | None] = mapped_column(Float, nullable=True)
    ended_ratio: Mapped[float | None] = mapped_column(Float, nullable=True)
    ended_attempt: Mapped[int | None] = mapped_column(Integer, nullable=True)

    robot: Mapped[Robot] = relationship(back_populates="sessions")
    trials: Mapped[list[Trial]] = relationship(back_populates="session", order_by="Trial.id")


class Trial(Base):
    """One trial attempt: its level, step parameters, lifecycle state, outcome and recording."""

    __tablename__ = "trials"
    __table_args__ = (Index("ix_trials_session_level", "session_id", "level_index"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"))
    level_index: Mapped[int] = mapped_column(Integer)
    ratio: Mapped[float] = mapped_column(Float)
    step_length: Mapped[float] = mapped_column(Float)
    step_count: Mapped[int] = mapped_column(Integer)
    step_time: Mapped[float] = mapped_column(Float)
    attempt: Mapped[int] = mapped_column(Integer)
    trial_number: Mapped[int] = mapped_column(Integer)
    state: Mapped[str] = mapped_column(String(16), default="ready")
    outcome: Mapped[str | None] = mapped_column(String(16), nullable=True)
    detected_outcome: Mapped[str | None] = mapped_column(String(16), nullable=True)
    invalid_reason: Mapped[str] = mapped_column(Text, default="")
    notes: Mapped[str] = mapped_column(Text, default="")
    bag_path: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    ended_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    reset_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)

    session: Mapped[Session] = relationship(back_populates="trials")
    events: Mapped[list[Event]] = relationship(back_populates="trial", order_by="Event.id")


class Event(Base):
    """A timestamped annotation: command sent, fall detected, outcome entered, operator note, override..."""

    __tablename__ = "events"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    trial_id: Mapped[int | None] = mapped_column(ForeignKey("trials.id", ondelete="CASCADE"), nullable=True, index=True)
    at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    kind: Mapped[str] = mapped_column(String(64))
    payload: Mapped[str] = mapped_column(Text, default="{}")

    trial: Mapped[Trial | None] = relationship(back_populates="events")


class AnalysisRun(Base):
    """One analysis of a session's recordings by one analysis version."""

    __tablename__ = "analysis_runs"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    session_id: Mapped[str] = mapped_column(ForeignKey("sessions.id", ondelete="CASCADE"), index=True)
    version: Mapped[str] = mapped_column(String(32))
    status: Mapped[str] = mapped_column(String(16), default="running")
    message: Mapped[str] = mapped_column(Text, default="")
    started_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)

    results: Mapped[list[AnalysisResult]] = relationship(back_populates="run", order_by="AnalysisResult.id")


class AnalysisResult(Base):
    """One named result of a run, for a trial or for a level (ratio): a scalar and/or a JSON document."""

    __tablename__ = "analysis_results"
    __table_args__ = (Index("ix_results_run_scope", "run_id", "scope"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("analysis_runs.id", ondelete="CASCADE"))
    scope: Mapped[str] = mapped_column(String(8))
    trial_id: Mapped[int | None] = mapped_column(ForeignKey("trials.id", ondelete="CASCADE"), nullable=True)
    ratio: Mapped[float | None] = mapped_column(Float, nullable=True)
    key: Mapped[str] = mapped_column(String(64))
    value: Mapped[float | None] = mapped_column(Float, nullable=True)
    data: Mapped[str] = mapped_column(Text, default="")

    run: Mapped[AnalysisRun] = relationship(back_populates="results")
