"""The recording's timelines: plant time and ticks made continuous across episodes.

A plant's clock restarts at every episode; the recording's ``sim_time`` and ``tick`` go on, each
episode starting one tick after the last one ended, so episodes lie side by side on one axis.
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from cbl.record import paths as P


class Clock:
    def __init__(self, dt: float | None = None):
        self.dt = dt  # seconds per control tick, when the plant says
        self.episode = 0
        self.tick_offset = 0
        self.time_offset = 0.0
        self.tick = 0  # last known tick and time within the episode
        self.time = 0.0
        self._end_tick = 0
        self._end_time = 0.0
        self._started = False
        self._starts: list[int] = []  # each episode's first global tick, and its number
        self._numbers: list[int] = []
        self._table: tuple[np.ndarray, np.ndarray] | None = None

    def start_episode(self, episode: int) -> None:
        self.episode = episode
        if self._started:
            self.tick_offset = self._end_tick + 1
            self.time_offset = self._end_time + (self.dt or 0.0)
        self._started = True
        self.tick, self.time = 0, 0.0
        self._starts.append(self.tick_offset)
        self._numbers.append(episode)
        self._table = None

    def follow_on(self, episodes: list[tuple[int, int, float]]) -> None:
        """Go on after ``episodes`` (each one's number, ticks and plant time) recorded
        elsewhere: laid side by side as recorded ones are, so a resumed run's recording starts
        where the stopped run's would have gone on."""
        for episode, ticks, time in episodes:
            self.start_episode(episode)
            self.end_episode(ticks, time)

    def end_episode(self, ticks: int, time: float) -> None:
        self.at(ticks, time)
        self._end_tick, self._end_time = self.global_tick(), self.global_time()

    def at(self, tick: int, time: float) -> None:
        """The plant is at ``tick`` and ``time`` of its episode. Where the control step is
        known the plant's time counts the ticks: a REPL's runs each count their ticks from 0
        while the plant's time goes on between them."""
        self._started = True
        if self.dt:
            tick = max(tick, round(time / self.dt))
        self.tick, self.time = max(tick, self.tick), max(time, self.time)
        self._end_tick = max(self._end_tick, self.global_tick())
        self._end_time = max(self._end_time, self.global_time())

    def at_time(self, time: float) -> None:
        """Only the plant time is known: the tick follows from the control step."""
        tick = round(time / self.dt) if self.dt else self.tick
        self.at(tick, time)

    def global_tick(self, tick: int | None = None) -> int:
        return self.tick_offset + (self.tick if tick is None else tick)

    def global_time(self, time: float | None = None) -> float:
        return self.time_offset + (self.time if time is None else time)

    def episodes_at(self, ticks: np.ndarray) -> np.ndarray:
        """The episode each global tick of ``ticks`` lies in (rows buffered across episodes)."""
        if not self._starts:
            return np.full(len(ticks), self.episode, dtype=np.int64)
        if self._table is None:
            self._table = (np.asarray(self._starts, dtype=np.int64),
                           np.asarray(self._numbers, dtype=np.int64))
        starts, numbers = self._table
        return numbers[np.maximum(np.searchsorted(starts, ticks, side="right") - 1, 0)]

    def index(self, ticks: np.ndarray, times: np.ndarray) -> list[rr.TimeColumn]:
        """The time columns of buffered per-tick rows: all three timelines, so that a viewer
        scrubbing by episode shows the signals and the scene too."""
        ticks = np.asarray(ticks).astype(np.int64)
        return [rr.TimeColumn(P.EPISODE, sequence=self.episodes_at(ticks)), *P.index(ticks, times)]

    def stamp(self, rec: rr.RecordingStream) -> None:
        """Set all three timelines to now, for the next ``rec.log``."""
        rec.set_time(P.EPISODE, sequence=self.episode)
        rec.set_time(P.TICK, sequence=self.global_tick())
        rec.set_time(P.SIM_TIME, duration=self.global_time())
