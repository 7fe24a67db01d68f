"""PyTorch datasets over gearbox-datagen Parquet datasets (one row per recording).

- :class:`WindowDataset`: map-style; the recordings of one split cut into windows of ``window`` samples
  (``hop`` apart, default ``window``: no overlap). Windows never cross recordings, so never splits either;
  ``recording_index`` gives each window's recording for grouped evaluation (majority vote per recording,
  ``GroupKFold``...). The split is held in memory as float32 (zero-copy from Arrow).
- :class:`StreamingDataset`: iterable; streams (shard, row group) units, dealt to distributed ranks and then
  to DataLoader workers (``units[rank::world_size][worker::num_workers]``) so that every row is read by
  exactly one worker of one rank; optional shuffling of the units (the same order on every rank, seeded by
  ``(seed, epoch)``; call :meth:`StreamingDataset.set_epoch`) and of the windows within a unit.

Both return ``(x, label)`` with ``x`` a float32 tensor ``[channels, window]`` (one channel per column of
``columns``: ``accel``, ``accel_<sensor>``, ``tacho``), optionally standardised per window and channel.
``input`` other than ``raw`` replaces each window by a representation of it (:mod:`training.inputs`:
``envelope`` and ``order`` spectra ``[channels, window/2]``, ``logspec`` ``[channels, freqs, frames]``),
standardised over each channel's values; :class:`WindowDataset` computes them once, when it is built.
``order_domain=N`` resamples each recording to N samples per revolution of the tacho shaft (computed order
tracking from the tacho pulses) before windowing: windows are then ``window`` angle samples long, which
removes the speed from the window length. ``fs=F`` instead resamples every recording whose ``fs_hz``
differs to F Hz (polyphase, see :func:`resample`), so a model trained at one rate reads data recorded at
another. :class:`FeatureDataset` gives one item per recording: the numeric columns beyond the standard
ones (stored condition indicators), for feature baselines. A corrupt or truncated shard, or one whose
sha256 is not the one ``dataset.json`` lists, raises :class:`datagen.dataset.storage.CorruptShardError`
naming the file.
"""
from __future__ import annotations

import fnmatch

import numpy as np
import pyarrow as pa
import torch
from torch.utils.data import Dataset, IterableDataset, get_worker_info

from datagen.dataset import storage

from .inputs import INPUTS, model_input

NORMALIZE = (None, "none", "per_window")


def _open(path) -> storage.Dataset:
    return path if isinstance(path, storage.Dataset) else storage.open_dataset(path)


def window_starts(offsets: np.ndarray, window: int, hop: int) -> tuple[np.ndarray, np.ndarray]:
    """``(recording index, start in the flat values)`` of every window of recordings ``offsets``
    (``values[offsets[r]:offsets[r+1]]`` is recording ``r``); a window never crosses a recording end."""
    lengths = np.diff(np.asarray(offsets, dtype=np.int64))
    count = np.where(lengths >= window, (lengths - window) // hop + 1, 0)
    rec = np.repeat(np.arange(len(lengths)), count)
    first = np.cumsum(count) - count
    k = np.arange(int(count.sum())) - np.repeat(first, count)
    return rec, offsets[:-1][rec] + k * hop


def tacho_edges(tacho: np.ndarray) -> np.ndarray:
    """Fractional sample positions of the tacho's rising edges (once per revolution).

    With ``i`` the last sample below 0.5 before an edge, the edge is at ``i + 1.5 - v[i] - v[i+1]``: exact
    for the simulator's pulses (a 0/1 pulse averaged over each sample interval, at most one sample partly
    high), within half a sample for a hard 0/1 pulse train, and the same offset at every pulse otherwise."""
    v = np.clip(np.asarray(tacho, dtype=np.float64), 0.0, 1.0)
    i = np.flatnonzero((v[:-1] < 0.5) & (v[1:] >= 0.5))
    return i + np.clip(1.5 - v[i] - v[i + 1], 0.0, 1.0)


def order_resample(signals: list[np.ndarray], tacho: np.ndarray, samples_per_rev: int) -> list[np.ndarray]:
    """Signals resampled at ``samples_per_rev`` equal angle steps of the tacho shaft, between its first and
    last pulse (monotone cubic interpolation of the pulse times, linear interpolation of the signals; no
    anti-alias filter: keep ``samples_per_rev`` x the highest shaft speed below the sample rate)."""
    from scipy.interpolate import PchipInterpolator

    edges = tacho_edges(tacho)
    if len(edges) < 2:
        raise ValueError("order_domain: fewer than two tacho pulses in a recording")
    revs = np.arange(len(edges), dtype=np.float64)
    grid = np.arange(int(round((len(edges) - 1) * samples_per_rev)), dtype=np.float64) / samples_per_rev
    t = PchipInterpolator(revs, edges)(grid) if len(edges) > 2 else np.interp(grid, revs, edges)
    idx = np.arange(len(tacho), dtype=np.float64)
    return [np.interp(t, idx, x).astype(np.float32) for x in signals]


def resample(x: np.ndarray, fs_from: float, fs_to: float) -> np.ndarray:
    """``x`` sampled at ``fs_from`` Hz resampled to ``fs_to`` Hz as float32 (``scipy.signal.resample_poly``:
    Kaiser-windowed anti-alias filter, the rate ratio as a fraction of denominator at most 2**15)."""
    if fs_from == fs_to:
        return x
    from fractions import Fraction

    from scipy.signal import resample_poly

    q = Fraction(float(fs_to) / float(fs_from)).limit_denominator(2**15)
    return resample_poly(x, q.numerator, q.denominator).astype(np.float32)


class _Signals:
    """The columns of some rows as flat float32 arrays sharing one offsets array, plus labels and ids."""

    def __init__(self, table, columns, order_domain, name: str, fs=None):
        self.labels = (table["label"].to_numpy().astype(np.int64) if "label" in table.column_names
                       else np.full(len(table), -1, np.int64))
        self.sample_ids = table["sample_id"].to_pylist()
        flats = [storage.flat_signal(table[c]) for c in columns]
        offsets = flats[0][1]
        for c, (_, off) in zip(columns, flats):
            if not np.array_equal(off, offsets):
                r = int(np.flatnonzero(np.diff(off) != np.diff(offsets))[0])
                raise ValueError(f"{name}: sample {self.sample_ids[r]}: {c} and {columns[0]} differ in length")
        self.values = [v for v, _ in flats]
        self.offsets = offsets
        rates = table["fs_hz"].to_numpy()
        self.rates = np.full(len(rates), float(order_domain or fs)) if order_domain or fs else rates.astype(float)
        if order_domain or (fs and (rates != fs).any()):
            tv, toff = storage.flat_signal(table["tacho"]) if order_domain else (None, None)
            per = []
            for r in range(len(offsets) - 1):
                a, b = offsets[r], offsets[r + 1]
                parts = [v[a:b] for v in self.values]
                try:
                    per.append(order_resample(parts, tv[toff[r]:toff[r + 1]], int(order_domain)) if order_domain
                               else [resample(p, rates[r], fs) for p in parts])
                except ValueError as e:
                    raise ValueError(f"{name}: sample {self.sample_ids[r]}: {e}") from None
            lengths = [len(p[0]) for p in per]
            self.offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
            self.values = [np.concatenate([p[c] for p in per]) if per else np.zeros(0, np.float32)
                           for c in range(len(columns))]

    def window(self, start: int, length: int, normalize, rec: int, representation: dict) -> np.ndarray:
        """The window at ``start`` of recording ``rec`` as the model reads it (``representation``: the
        ``input``, ``band`` and ``nperseg`` of :func:`training.inputs.model_input`)."""
        x = model_input(np.stack([v[start:start + length] for v in self.values]), rate=self.rates[rec],
                        **representation)
        if normalize == "per_window":
            axes = tuple(range(1, x.ndim))
            x = x - x.mean(axis=axes, keepdims=True)
            std = x.std(axis=axes, keepdims=True)
            x = x / np.where(std > 0, std, 1.0)
        return x.astype(np.float32, copy=False)


def _representation(input, band, nperseg, order_domain) -> dict:
    if input not in INPUTS:
        raise ValueError(f"input: one of {', '.join(INPUTS)}, not {input!r}")
    if input == "order" and not order_domain:
        raise ValueError("input order: needs order_domain (samples per revolution of the tacho shaft)")
    if band is not None:
        if input != "envelope":
            raise ValueError(f"band: only for input envelope, not {input}")
        band = (float(band[0]), float(band[1]))
        if not 0 < band[0] < band[1]:
            raise ValueError(f"band: need 0 < lo < hi, not {band[0]:g} {band[1]:g}")
    return {"kind": input, "band": band, "nperseg": int(nperseg)}


def _check(window, hop, columns, normalize, order_domain, fs):
    if order_domain and fs:
        raise ValueError("order_domain and fs exclude each other: order-domain windows do not depend on the rate")
    window = int(window)
    hop = window if hop is None else int(hop)
    if window < 1 or hop < 1:
        raise ValueError(f"window and hop must be positive (window={window}, hop={hop})")
    if isinstance(columns, str):
        columns = (columns,)
    if not columns:
        raise ValueError("columns: at least one signal column")
    if normalize not in NORMALIZE:
        raise ValueError(f"normalize: one of {NORMALIZE}, not {normalize!r}")
    return window, hop, list(columns)


def _needed(columns, order_domain, labelled=True):
    return list(dict.fromkeys([*columns, *(["label"] if labelled else []), "sample_id", "fs_hz",
                               *(["tacho"] if order_domain else [])]))


LABEL_COLUMNS = ("label", "label_name")


def _scalar_columns(ds: storage.Dataset, labelled: bool = True) -> list[str]:
    return [f.name for f in ds.schema if not storage.is_signal(f.type) and f.name != "params"
            and (labelled or f.name not in LABEL_COLUMNS)]


class WindowDataset(Dataset):
    """Windows of the recordings of one split (map-style).

    ``path`` a dataset folder or URL (or an open :class:`~datagen.dataset.storage.Dataset`); ``columns``
    the signal columns stacked as channels. Attributes: ``recording_index`` (window -> recording of the
    split), ``labels`` (per window), ``sample_ids`` (per recording), ``recordings`` (a pandas DataFrame of
    the split's scalar columns, one row per recording, same order), ``label_names``. ``labelled=False``
    reads neither ``label`` nor ``label_name`` (unlabelled target data for domain adaptation): every
    label is -1.
    """

    def __init__(self, path, split: str, window: int = 2048, hop: int | None = None, columns=("accel",),
                 normalize: str | None = "per_window", order_domain: int | None = None, fs: float | None = None,
                 input: str = "raw", band=None, nperseg: int = 128, labelled: bool = True):
        self.window, self.hop, self.columns = _check(window, hop, columns, normalize, order_domain, fs)
        self.normalize, self.order_domain, self.fs, self.split = normalize, order_domain, fs, split
        self.representation = _representation(input, band, nperseg, order_domain)
        ds = _open(path)
        self.label_names = ds.label_names if labelled else None
        scalars = _scalar_columns(ds, labelled)
        table = ds.to_table(split, columns=list(dict.fromkeys(scalars + _needed(self.columns, order_domain, labelled))))
        self._signals = _Signals(table, self.columns, order_domain, f"{ds.url} [{split}]", fs)
        self.recordings = table.select(scalars).to_pandas()
        self.sample_ids = self._signals.sample_ids
        self.recording_index, self._starts = window_starts(self._signals.offsets, self.window, self.hop)
        self.labels = self._signals.labels[self.recording_index]
        self._inputs = None if input == "raw" else [self._window(i) for i in range(len(self))]

    def __len__(self) -> int:
        return len(self._starts)

    def _window(self, i: int) -> np.ndarray:
        return self._signals.window(int(self._starts[i]), self.window, self.normalize, int(self.recording_index[i]),
                                    self.representation)

    def __getitem__(self, i: int):
        if not -len(self) <= i < len(self):
            raise IndexError(f"window {i} of {len(self)}")
        x = self._window(i) if self._inputs is None else self._inputs[i]
        return torch.from_numpy(x), int(self.labels[i])

    @property
    def num_channels(self) -> int:
        return len(self.columns)


def _distributed(rank, world_size) -> tuple[int, int]:
    if rank is None or world_size is None:
        dist = torch.distributed
        on = dist.is_available() and dist.is_initialized()
        rank = (dist.get_rank() if on else 0) if rank is None else rank
        world_size = (dist.get_world_size() if on else 1) if world_size is None else world_size
    if not 0 <= rank < world_size:
        raise ValueError(f"rank {rank} not in 0..{world_size - 1}")
    return int(rank), int(world_size)


class StreamingDataset(IterableDataset):
    """Windows of one split streamed by row group (iterable), sharded by rank and DataLoader worker.

    ``rank``/``world_size`` default to :mod:`torch.distributed` when it is initialised (else 0 and 1).
    With ``shuffle``, the units are permuted by ``(seed, epoch)`` (identical on every rank) and the windows
    of a unit by ``(seed, epoch, unit)`` (independent of the worker count). ``return_sample_id`` yields
    ``(x, label, sample_id)``. Ranks can receive different numbers of windows when the units do not divide
    evenly (``units_for(rank)`` tells); for DDP, give each rank a fixed number of steps or use
    ``torch.distributed.algorithms.Join``.
    """

    def __init__(self, path, split: str, window: int = 2048, hop: int | None = None, columns=("accel",),
                 normalize: str | None = "per_window", order_domain: int | None = None, shuffle: bool = False,
                 seed: int = 0, rank: int | None = None, world_size: int | None = None,
                 return_sample_id: bool = False, fs: float | None = None, input: str = "raw", band=None,
                 nperseg: int = 128):
        super().__init__()
        self.window, self.hop, self.columns = _check(window, hop, columns, normalize, order_domain, fs)
        self.representation = _representation(input, band, nperseg, order_domain)
        self.normalize, self.order_domain, self.fs, self.split = normalize, order_domain, fs, split
        self.shuffle, self.seed, self.epoch, self.return_sample_id = shuffle, int(seed), 0, return_sample_id
        self.rank, self.world_size = _distributed(rank, world_size)
        self._ds = _open(path)
        self.label_names = self._ds.label_names
        self.units = self._ds.row_groups(split)  # reads every footer: a truncated shard fails here

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def _order(self) -> list[int]:
        order = np.arange(len(self.units))
        if self.shuffle:
            order = np.random.default_rng([self.seed, self.epoch]).permutation(order)
        return [int(u) for u in order]

    def units_for(self, rank: int | None = None, worker: int = 0, num_workers: int = 1) -> list[int]:
        """Indices into ``units`` read by ``worker`` of ``num_workers`` on ``rank`` this epoch."""
        rank = self.rank if rank is None else rank
        return self._order()[rank::self.world_size][worker::num_workers]

    def __iter__(self):
        info = get_worker_info()
        mine = self.units_for(self.rank, info.id if info else 0, info.num_workers if info else 1)
        need = _needed(self.columns, self.order_domain)
        for u in mine:
            unit = self.units[u]
            table = self._ds.read_row_group(unit, columns=need)
            sig = _Signals(table, self.columns, self.order_domain, self._ds.name(unit.path), self.fs)
            rec, starts = window_starts(sig.offsets, self.window, self.hop)
            order = np.arange(len(starts))
            if self.shuffle:
                order = np.random.default_rng([self.seed, self.epoch, u]).permutation(order)
            for j in order:
                x = torch.from_numpy(sig.window(int(starts[j]), self.window, self.normalize, int(rec[j]),
                                                self.representation))
                label = int(sig.labels[rec[j]])
                yield (x, label, sig.sample_ids[rec[j]]) if self.return_sample_id else (x, label)


def feature_columns(schema: pa.Schema, pattern: str | None = None) -> list[str]:
    """The numeric scalar columns beyond the standard ones (labels, conditions, provenance): the stored
    condition indicators; ``pattern`` (fnmatch, e.g. ``ind_*``) keeps only the matching ones."""
    names = [f.name for f in schema if f.name not in storage.BASE_COLUMNS
             and (pa.types.is_floating(f.type) or pa.types.is_integer(f.type))]
    return [n for n in names if pattern is None or fnmatch.fnmatchcase(n, pattern)]


class FeatureDataset(Dataset):
    """One item per recording of one split (map-style): ``(x, label)`` with ``x`` the float32 vector of the
    numeric ``columns`` (default: every :func:`feature_columns`). Attributes as :class:`WindowDataset`:
    ``labels``, ``sample_ids``, ``recording_index`` (item -> recording: the identity), ``recordings``,
    ``label_names``; ``features`` the ``(recordings, columns)`` array."""

    def __init__(self, path, split: str, columns=None):
        ds = _open(path)
        self.split, self.label_names = split, ds.label_names
        self.columns = list(columns) if columns is not None else feature_columns(ds.schema)
        if not self.columns:
            raise ValueError(f"{ds.url}: no numeric feature columns beyond the standard ones (condition indicators)")
        scalars = _scalar_columns(ds)
        table = ds.to_table(split, columns=list(dict.fromkeys(scalars + self.columns)))
        self.features = np.stack([table[c].to_numpy().astype(np.float32) for c in self.columns], axis=1)
        self.labels = table["label"].to_numpy().astype(np.int64)
        self.sample_ids = table["sample_id"].to_pylist()
        self.recordings = table.select(scalars).to_pandas()
        self.recording_index = np.arange(len(self.labels))

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, i: int):
        return torch.from_numpy(self.features[i]), int(self.labels[i])
