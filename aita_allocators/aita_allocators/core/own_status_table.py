"""The gossip table of ``gossip: own_status``: a packet carries its sender's own entry only, so a
step changes one entry per robot, and the table keeps its beliefs' sums as they change
instead of passing over the roster.

What it keeps beside the whole-roster :class:`GossipTable` (which it is, and which stays
exact): each robot's work totals over its table (the demand), its count per task of the
other robots that still count as working supply, and an expiry ring: the robot taken with
first-hand step ``h`` sits in slot ``h % R`` of its row, so that the entries falling out of
``gone_after`` each step are found without a pass. The robot's own entry is counted when
supply is asked (it is noted every step). A row whose ring cannot hold an entry (two live
entries in one slot, or a step beyond the ring) is counted by a pass from then on: slower,
never different. Every result equals the whole-roster table's (a property test compares).
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aita_allocators.core.demand import DemandParams, demand_of_totals, growth
from aita_allocators.core.gossip_table import GossipTable, _supply
from aita_allocators.core.interface import Inbox, OwnStatus
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS

# Ring rows at most (times the batch): a gone_after longer than the ring makes rows counted by a pass.
_RING_ENTRIES = 1 << 26


@dataclass
class OwnStatusTable(GossipTable):
    """The hosted robots' tables with the sums their beliefs need (see the module's docstring)."""

    work_total: np.ndarray  # int64 [B, 3]: work summed over each row's table
    supply_others: np.ndarray  # int64 [B, 3]: other robots counted as working on each task
    ring: np.ndarray  # int32 [R, B]: robot taken with first-hand step h at [h % R, b], -1 empty
    by_pass: np.ndarray  # bool [B]: rows whose supply is counted by a pass
    clock: np.ndarray  # int64 [1]: entries first-hand at or before this step no longer count
    gone_after: int

    @classmethod
    def initial_own(cls, robot_ids: np.ndarray, roster: int, gone_after: int) -> OwnStatusTable:
        """Knowing nobody yet; the ring sized for ``gone_after``."""
        base = GossipTable.initial(robot_ids, roster)
        batch = base.robot_ids.shape[0]
        rows = max(4, min(gone_after + 4, _RING_ENTRIES // max(batch, 1)))
        return cls(base.robot_ids, base.task, base.state, base.work, base.heard,
                   work_total=np.zeros((batch, N_TASKS), np.int64), supply_others=np.zeros((batch, N_TASKS), np.int64),
                   ring=np.full((rows, batch), -1, np.int32), by_pass=np.zeros(batch, bool),
                   clock=np.full(1, -1, np.int64), gone_after=gone_after)

    def copy(self) -> OwnStatusTable:
        """A deep copy."""
        return OwnStatusTable(self.robot_ids.copy(), self.task.copy(), self.state.copy(), self.work.copy(),
                              self.heard.copy(), self.work_total.copy(), self.supply_others.copy(), self.ring.copy(),
                              self.by_pass.copy(), self.clock.copy(), self.gone_after)

    def merge(self, inbox: Inbox) -> None:
        """Fold each robot's delivered packet's own entry into its table, in place."""
        _take(*_delivered(inbox), self.robot_ids, self.task, self.state, self.work, self.heard, self.work_total,
              self.supply_others, self.ring, self.by_pass, self.clock, FIRST_WORKING_STATE)

    def note_self(self, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray) -> None:
        """Each robot knows itself exactly and first-hand, now."""
        _note_own(self.robot_ids, step, np.asarray(task, np.int8), np.asarray(state, np.int8),
                  np.asarray(work, np.uint32), self.task, self.state, self.work, self.heard, self.work_total)

    def refresh(self, inbox: Inbox, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray,
                params: DemandParams) -> np.ndarray:
        """Forget what fell out of ``gone_after``, :meth:`merge`, :meth:`note_self`, then
        :meth:`demand`, in one compiled call: the whole-roster table's results, at a cost that
        does not grow with it."""
        return _refresh(step - self.gone_after - 1, *_delivered(inbox), self.robot_ids, step,
                        np.asarray(task, np.int8), np.asarray(state, np.int8), np.asarray(work, np.uint32),
                        self.task, self.state, self.work,
                        self.heard, self.work_total, self.supply_others, self.ring, self.by_pass, self.clock,
                        FIRST_WORKING_STATE, float(params.initial[0]), float(params.initial[1]),
                        float(params.initial[2]), growth(params, step))

    def supply(self, step: int, gone_after: int) -> np.ndarray:
        """[B, 3]: believed robots working on each task."""
        if gone_after != self.gone_after or max(step - gone_after - 1, -1) < self.clock[0]:
            # Another horizon, or a step before what was already forgotten (nothing is before
            # step 0): the pass.
            return super().supply(step, gone_after)
        self._expire(step)
        out = _own_supply(self.robot_ids, step, gone_after, self.task, self.state, self.heard, self.supply_others,
                          FIRST_WORKING_STATE)
        if self.by_pass.any():
            rows = np.flatnonzero(self.by_pass)
            out[rows] = _supply(self.task[rows], self.state[rows], self.heard[rows], step, gone_after, N_TASKS,
                                FIRST_WORKING_STATE)
        return out

    def demand(self, step: int, params: DemandParams) -> np.ndarray:
        """[B, 3]: believed demand, from the work totals."""
        return _demand_of(self.work_total, float(params.initial[0]), float(params.initial[1]),
                          float(params.initial[2]), growth(params, step))

    def packets(self, data: np.ndarray | None = None) -> OwnStatus:
        """Each robot's own entry (copies)."""
        ids = self.robot_ids
        task, state, work, heard = _own_entries(ids, self.task, self.state, self.work, self.heard)
        return OwnStatus(sender=ids, task=task, state=state, work=work, heard=heard,
                         data=np.zeros((ids.shape[0], 0)) if data is None else data)

    def _expire(self, step: int) -> None:
        _expire(step - self.gone_after - 1, self.ring, self.task, self.state, self.heard, self.supply_others,
                self.clock, FIRST_WORKING_STATE)


def _delivered(inbox: Inbox) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What the kernels take of an inbox: each robot's packet row, then the packets' own
    entries (sender, task, state, work, heard), each in the one dtype they are compiled for."""
    own = OwnStatus.of(inbox.packets)
    return (np.asarray(inbox.packet, np.int64), np.asarray(own.sender, np.int64), np.asarray(own.task, np.int8),
            np.asarray(own.state, np.int8), np.asarray(own.work, np.uint32), np.asarray(own.heard, np.int64))


@nb.njit(cache=True)
def _working(task: int, state: int, working_from: int) -> bool:
    return state >= working_from and task >= 0


@nb.njit(cache=True)
def _expire(upto: int, ring: np.ndarray, task: np.ndarray, state: np.ndarray, heard: np.ndarray, supply: np.ndarray,
            clock: np.ndarray, working_from: int) -> None:
    """Entries first-hand at or before ``upto`` stop counting. A slot's robot is the entry
    it was pushed for only while its first-hand step still maps to the slot and lies in the
    window being forgotten (a robot heard of again since sits in another slot)."""
    before = clock[0]
    if upto <= before:
        return
    rows = ring.shape[0]
    for h in range(max(before + 1, upto - rows + 1), upto + 1):
        slot = h % rows
        for b in range(ring.shape[1]):
            j = ring[slot, b]
            if j < 0:
                continue
            hj = heard[b, j]
            if hj % rows == slot and before < hj <= upto and _working(task[b, j], state[b, j], working_from):
                supply[b, task[b, j]] -= 1
            ring[slot, b] = -1
    clock[0] = upto


@nb.njit(cache=True)
def _take(packet: np.ndarray, o_sender: np.ndarray, o_task: np.ndarray, o_state: np.ndarray, o_work: np.ndarray,
          o_heard: np.ndarray, robot_ids: np.ndarray, task: np.ndarray, state: np.ndarray, work: np.ndarray,
          heard: np.ndarray, work_total: np.ndarray, supply: np.ndarray, ring: np.ndarray, by_pass: np.ndarray,
          clock: np.ndarray, working_from: int) -> None:
    """Row b takes packet ``packet[b]``'s entry if it is fresher (work: the larger, always),
    as the whole-roster merge does, keeping the sums and the ring."""
    rows, now = ring.shape[0], clock[0]
    for b in range(packet.shape[0]):
        src = packet[b]
        if src < 0:
            continue
        j = o_sender[src]
        if j == robot_ids[b]:
            continue  # one's own entry is noted, never heard (the radio never delivers it)
        for t in range(work.shape[2]):
            mine, theirs = work[b, j, t], o_work[src, t]
            if theirs > mine:
                work_total[b, t] += np.int64(theirs) - np.int64(mine)
                work[b, j, t] = theirs
        h = o_heard[src]
        if h <= heard[b, j]:
            continue
        if heard[b, j] > now and _working(task[b, j], state[b, j], working_from):
            supply[b, task[b, j]] -= 1
        task[b, j], state[b, j], heard[b, j] = o_task[src], o_state[src], h
        if h <= now or not _working(o_task[src], o_state[src], working_from):
            continue
        supply[b, o_task[src]] += 1
        if h >= now + rows:
            by_pass[b] = True  # beyond the ring
            continue
        slot = h % rows
        other = ring[slot, b]
        if other >= 0 and other != j and heard[b, other] % rows == slot and heard[b, other] > now:
            by_pass[b] = True  # two live entries in one slot
        else:
            ring[slot, b] = j


@nb.njit(cache=True)
def _note_own(robot_ids: np.ndarray, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray,
              t_task: np.ndarray, t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray,
              work_total: np.ndarray) -> None:
    for b in range(robot_ids.shape[0]):
        j = robot_ids[b]
        t_task[b, j], t_state[b, j], t_heard[b, j] = task[b], state[b], step
        for t in range(t_work.shape[2]):
            work_total[b, t] += np.int64(work[b, t]) - np.int64(t_work[b, j, t])
            t_work[b, j, t] = work[b, t]


@nb.njit(cache=True)
def _own_supply(robot_ids: np.ndarray, step: int, gone_after: int, task: np.ndarray, state: np.ndarray,
                heard: np.ndarray, supply_others: np.ndarray, working_from: int) -> np.ndarray:
    out = supply_others.copy()
    for b in range(robot_ids.shape[0]):
        j = robot_ids[b]
        h = heard[b, j]
        if h >= 0 and step - h <= gone_after and _working(task[b, j], state[b, j], working_from):
            out[b, task[b, j]] += 1
    return out


@nb.njit(cache=True)
def _demand_of(work_total: np.ndarray, initial_0: float, initial_1: float, initial_2: float,
               grown: float) -> np.ndarray:
    """The whole-roster table's demand from the same int64 totals (the same float operations)."""
    out = np.empty((work_total.shape[0], N_TASKS))
    for b in range(work_total.shape[0]):
        out[b, 0], out[b, 1], out[b, 2] = demand_of_totals(initial_0, initial_1, initial_2, grown,
                                                           float(work_total[b, 0]), float(work_total[b, 1]),
                                                           float(work_total[b, 2]))
    return out


@nb.njit(cache=True)
def _refresh(upto: int, packet: np.ndarray, o_sender: np.ndarray, o_task: np.ndarray, o_state: np.ndarray,
             o_work: np.ndarray, o_heard: np.ndarray, robot_ids: np.ndarray, step: int, task: np.ndarray,
             state: np.ndarray, work: np.ndarray, t_task: np.ndarray, t_state: np.ndarray, t_work: np.ndarray,
             t_heard: np.ndarray, work_total: np.ndarray, supply: np.ndarray, ring: np.ndarray, by_pass: np.ndarray,
             clock: np.ndarray, working_from: int, initial_0: float, initial_1: float, initial_2: float,
             grown: float) -> np.ndarray:
    _expire(upto, ring, t_task, t_state, t_heard, supply, clock, working_from)
    _take(packet, o_sender, o_task, o_state, o_work, o_heard, robot_ids, t_task, t_state, t_work, t_heard, work_total,
          supply, ring, by_pass, clock, working_from)
    _note_own(robot_ids, step, task, state, work, t_task, t_state, t_work, t_heard, work_total)
    return _demand_of(work_total, initial_0, initial_1, initial_2, grown)


@nb.njit(cache=True)
def _own_entries(robot_ids: np.ndarray, task: np.ndarray, state: np.ndarray, work: np.ndarray,
                 heard: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    batch = robot_ids.shape[0]
    o_task, o_state = np.empty(batch, np.int8), np.empty(batch, np.int8)
    o_work, o_heard = np.empty((batch, work.shape[2]), np.uint32), np.empty(batch, np.int64)
    for b in range(batch):
        j = robot_ids[b]
        o_task[b], o_state[b], o_heard[b] = task[b, j], state[b, j], heard[b, j]
        for t in range(work.shape[2]):
            o_work[b, t] = work[b, j, t]
    return o_task, o_state, o_work, o_heard


def new_table(robot_ids: np.ndarray, roster: int, gossip: str, gone_after: int) -> GossipTable:
    """The table a gossip allocator keeps: whole-roster (``table``) or own-status."""
    if gossip == "own_status":
        return OwnStatusTable.initial_own(robot_ids, roster, gone_after)
    return GossipTable.initial(robot_ids, roster)
