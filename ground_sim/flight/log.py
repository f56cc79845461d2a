"""
Time histories of a run assembled from the sim's named vectors (live topics or a bag).

The simulator publishes named vectors (``sensor_msgs/JointState`` used as name/value pairs)
on several topics; :class:`FlightLog` appends one row per ``/ground_sim/outputs`` sample, so
all channels share the outputs' time base, and joins the other topics by their stamps, not in
arrival order (DDS delivers each topic in order, but not the topics in step with each other: a
state that arrives after the outputs of the same step still lands in their row). A continuous
channel (states, surface position) is interpolated linearly between the samples stamped
around the row, so a sample the transport dropped under load (a reliable writer with a short
history overwrites what a slow reader has not taken) costs millimetres, not a stale value;
a discrete one (command, law status) holds the newest sample stamped at or before the row.
Pure Python: the bring-up node feeds it from subscriptions,
``ground_sim.recording.export`` from an MCAP file; both then reuse the offline harness's event
detector (:func:`ground_sim.flight.events.events_from_history`) and plots
(:func:`ground_sim.analysis.figures.plot_takeoff`). The channels are those the harness records
(:data:`ground_sim.flight.channels.CHANNELS`).
"""

import math

import numpy as np

from ground_sim.flight.channels import CHANNELS

#: channel -> (topic, name in that topic's vector, continuous: interpolated, else held)
SOURCES = {
    'x_e': ('/ground_sim/state', 'x_e', True),
    'y_e': ('/ground_sim/state', 'y_e', True),
    'psi': ('/ground_sim/state', 'psi', True),      # small on a takeoff: no wrap at +-pi
    'theta': ('/ground_sim/state', 'theta', True),
    'q': ('/ground_sim/state', 'q', True),
    'delta_e': ('/ground_sim/surfaces', 'elevator', True),
    'delta_e_cmd': ('/ground_sim/command', 'delta_e', False),
    'theta_limit': ('/fbw/status', 'theta_limit', False),
    'protection_active': ('/fbw/status', 'protection_active', False),
}
OUTPUTS_TOPIC = '/ground_sim/outputs'
TOPICS = tuple(sorted({OUTPUTS_TOPIC} | {t for t, _, _ in SOURCES.values()}))


class FlightLog:
    """Collect named vectors and build the time histories of ``channels.CHANNELS``."""

    def __init__(self):
        self.latest = {t: {} for t in TOPICS}
        self.rows = []
        #: topic -> [(stamp [s], {name: value})] for the topics joined by stamp
        self.samples = {t: [] for t in TOPICS if t != OUTPUTS_TOPIC}

    def on_vector(self, topic, t, names, values):
        """
        Take one named vector of ``topic`` stamped ``t`` [s] (sim time).

        A sample of ``/ground_sim/outputs`` appends a row; non-finite values are kept as NaN.
        :attr:`rows` are built live from the newest sample of each topic received (for the
        progress line); :meth:`history` joins the topics by stamp.

        """
        if topic not in self.latest:
            return
        store = self.latest[topic]
        sample = {}
        for n, v in zip(names, values):
            v = float(v)
            sample[n] = v if math.isfinite(v) else math.nan
        store.update(sample)
        if topic == OUTPUTS_TOPIC:
            self.rows.append(self._row(t))
        else:
            self.samples[topic].append((float(t), sample))

    def _row(self, t):
        out = self.latest[OUTPUTS_TOPIC]
        row = {}
        for ch in CHANNELS:
            if ch == 't':
                row[ch] = float(t)
            elif ch in SOURCES:
                topic, name, _ = SOURCES[ch]
                row[ch] = self.latest[topic].get(name, math.nan)
            else:
                row[ch] = out.get(ch, math.nan)
        row['theta_ref'] = math.nan
        return row

    def history(self):
        """
        Dict channel -> array over all rows (``channels.CHANNELS``).

        The channels of the outputs topic are its samples; a channel of another topic
        (:data:`SOURCES`) is that topic's samples with that name at each row's stamp ``t``:
        the sample stamped ``t`` when there is one (the last received among equal stamps),
        else, for a continuous channel, the linear interpolation between the samples stamped
        around ``t`` and, for a discrete one, the newest stamped before; after the last
        sample its value; NaN before the first.

        """
        hist = {ch: np.array([r[ch] for r in self.rows], dtype=float) for ch in CHANNELS}
        t = hist['t']
        for ch, (topic, name, continuous) in SOURCES.items():
            if ch in hist:
                hist[ch] = _resample(self.samples[topic], name, t, continuous)
        return hist

    def __len__(self):
        """Return the number of rows (outputs samples)."""
        return len(self.rows)


def _resample(samples, name, t, continuous):
    """
    Values of ``name`` at the times ``t`` [s] from ``samples`` (a list of ``(stamp, {name:
    value})`` in arrival order; those without ``name`` are skipped): see
    :meth:`FlightLog.history`. NaN before the first sample.

    """
    out = np.full(len(t), math.nan)
    have = [(s, v[name]) for s, v in samples if name in v]
    if not have or len(t) == 0:
        return out
    stamps = np.array([s for s, _ in have])
    values = np.array([v for _, v in have])
    order = np.argsort(stamps, kind='stable')           # equal stamps keep arrival order
    stamps, values = stamps[order], values[order]
    last = np.append(stamps[1:] != stamps[:-1], True)   # the last received of equal stamps
    stamps, values = stamps[last], values[last]
    idx = np.searchsorted(stamps, t, side='right') - 1  # the last sample with stamp <= t
    known = idx >= 0
    out[known] = values[idx[known]]
    if continuous:
        # between two samples (none stamped at t): the straight line through them
        gap = known & (idx < len(stamps) - 1)
        gap[gap] = stamps[idx[gap]] != t[gap]
        i = idx[gap]
        w = (t[gap] - stamps[i]) / (stamps[i + 1] - stamps[i])
        out[gap] = values[i] + w * (values[i + 1] - values[i])
    return out
