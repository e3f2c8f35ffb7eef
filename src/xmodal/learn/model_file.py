"""What a saved phase-2 model needs in order to be used, stored in its model.pt and checked on load.

A model travels between machines and labs (DVC remotes), away from the config that trained it. So
its file records the window it reads, the channels in their order, the target layout, the rate,
the box and shape classes its outputs are scaled to, a digest of the scalers its inputs were
normalised with, the transfer strategy and the package version. `check_inputs` compares that with
the dataset and scalers a user hands it and names every difference.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import torch

from xmodal import __version__
from xmodal.core.artifacts import load_tensors
from xmodal.core.digests import file_digest
from xmodal.core.errors import InputError
from xmodal.raw.metadata import DatasetMetadata


@dataclass(frozen=True)
class HapticModelInfo:
    strategy: str
    window_length: int
    window_stride: int
    rate_hz: float
    channels: tuple[str, ...]
    targets: tuple[str, ...]
    shape_classes: dict[str, float]
    box_inner_mm: tuple[float, ...]
    scalers_digest: str
    xmodal_version: str

    @classmethod
    def describe(
        cls, strategy: str, window: dict, meta: DatasetMetadata, channels, targets, scalers_path
    ) -> HapticModelInfo:
        return cls(
            strategy,
            int(window["length"]),
            int(window["stride"]),
            float(window.get("rate_hz", meta.rate_hz)),  # the rate the windows were cut at (ingestion resamples)
            tuple(map(str, channels)),
            tuple(map(str, targets)),
            dict(meta.shape_classes),
            tuple(meta.box_inner_mm),
            file_digest([scalers_path]),
            __version__,
        )

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, raw: dict, where: Path | str) -> HapticModelInfo:
        try:
            info = cls(**{**raw, **{k: tuple(raw[k]) for k in ("channels", "targets", "box_inner_mm")}})
        except (TypeError, KeyError) as err:
            raise InputError(where, f"the model's description is incomplete ({err})") from err
        info._check(where)
        return info

    def _check(self, where: Path | str) -> None:
        """Refuse a description no model could have been trained with (a hand-edited or damaged file)."""
        for name in ("window_length", "window_stride"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise InputError(where, f"records a {name} of {value!r} steps: it must be a positive integer")
        if not isinstance(self.rate_hz, int | float) or not self.rate_hz > 0:
            raise InputError(where, f"records a window rate of {self.rate_hz!r} Hz: it must be positive")
        if not self.channels:
            raise InputError(where, "records no input channels")

    def check_inputs(self, meta: DatasetMetadata, scalers: dict, scalers_path: Path | str, where: Path | str) -> None:
        """Refuse a dataset or scalers other than the model was trained for, naming every difference."""
        problems = []
        missing = [c for c in self.channels if c not in meta.channel_names]  # the model reads its own, by name
        if missing:
            problems.append(f"the dataset lacks channel(s) {missing} that the model reads")
        if float(meta.rate_hz) != self.rate_hz:
            problems.append(f"the dataset is at {meta.rate_hz} Hz, the model reads windows at {self.rate_hz} Hz")
        if dict(meta.shape_classes) != self.shape_classes:
            problems.append(f"shape classes {meta.shape_classes} differ from the model's {self.shape_classes}")
        if tuple(meta.box_inner_mm) != self.box_inner_mm:
            problems.append(
                f"box inner size {list(meta.box_inner_mm)} mm differs from the model's {list(self.box_inner_mm)} mm"
            )
        if not set(self.channels) <= set(scalers.get("channels", {})):
            problems.append(f"the scalers {scalers_path} do not cover every channel the model reads")
        elif file_digest([scalers_path]) != self.scalers_digest:
            problems.append(
                f"the scalers {scalers_path} are not the ones the model was trained with "
                f"(digest {file_digest([scalers_path])}, model expects {self.scalers_digest})"
            )
        if problems:
            raise InputError(where, "does not fit these inputs: " + "; ".join(problems))


def save_haptic(path: Path | str, state: dict, params: dict, n_channels: int, info: HapticModelInfo) -> None:
    torch.save(
        {"model": state, "params": params, "strategy": info.strategy, "n_channels": n_channels, "info": info.to_dict()},
        path,
    )


def read_haptic(path: Path | str) -> dict:
    """The saved payload of a phase-2 model.pt (tensors and plain values only: nothing is executed)."""
    saved = load_tensors(path, "phase-2 model file")
    if not {"model", "params", "n_channels"} <= set(saved):
        raise InputError(path, "is not a phase-2 model file (no model, params and n_channels)")
    if "info" not in saved:
        raise InputError(
            path, "does not record its window, channels and scalers (an older xmodal wrote it): train it again"
        )
    saved["info"] = info = HapticModelInfo.from_dict(saved["info"], path)
    if saved["n_channels"] != len(info.channels):
        raise InputError(
            path,
            f"its weights read {saved['n_channels']} channel(s) but it records {len(info.channels)} "
            f"({list(info.channels)}): the file is inconsistent; train it again",
        )
    return saved
