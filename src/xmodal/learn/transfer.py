"""Latent transfer from phase 1 to phase 2: the named strategies and the artifact they need.

Strategies (config: learning.strategies):
  none        baseline: phase 2 from scratch.
  head        the phase-1 head (15 -> 5) and any other layer of the same shape (the encoder's
              128 -> 15 layer) initialise phase 2, which is then fine-tuned.
  distill     head, plus a loss pulling phase 2's last hidden state towards the phase-1 latent of
              the camera frame at the window's end (frames are used in training only).
  init_state  head, plus the LSTM starts from the phase-1 latent of the window's first frame.
              It needs the camera at inference: an oracle, not a deployable method.

Reference runs, listed in the same config list (learn.models.reference, learn.trees):
  gru_none, gru_head, gru_distill  the GRU reference from scratch, with its head initialised from
              phase 1, or with head and distillation into the latent-sized layer.
  trees       ExtraTrees on window summary features: no transfer.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from xmodal.core.errors import InputError
from xmodal.learn.models.outputs import N_REGRESSED
from xmodal.learn.models.vision import VisionVAE
from xmodal.learn.vision import images_tensor, load_vision
from xmodal.raw.format import read_image

log = logging.getLogger("xmodal.learn.transfer")
# phase-2 parameter <- phase-1 parameter, copied where the shapes match
MATCHING_LAYERS = {
    "head.weight": "head.weight",
    "head.bias": "head.bias",
    "encoder.2.weight": "fc3.weight",
    "encoder.2.bias": "fc3.bias",
}


def transferred_state(own: dict, source: dict, layers: dict) -> dict:
    """own's state with each phase-2 layer in `layers` (phase-2 name -> phase-1 name) copied from the
    phase-1 state, where the shapes match. A class-loss head has more outputs than phase 1's: its
    position and orientation rows are copied, its shape logits keep their initialisation."""
    state = dict(own)
    for dst, src in layers.items():
        if src not in source or dst not in own:
            continue
        value = source[src]
        if value.shape == own[dst].shape:
            state[dst] = value.clone()
        elif dst.startswith("head.") and value.shape[1:] == own[dst].shape[1:]:
            state[dst] = own[dst].clone()
            state[dst][:N_REGRESSED] = value[:N_REGRESSED]
    return state


def frames_at(
    shard_root: Path, recordings: np.ndarray, objects: np.ndarray, steps: np.ndarray, split: str, rate_hz: float
) -> list[Path]:
    """The camera frame nearest in time to each (recording, step) of a window set."""
    paths, cache = [], {}
    for rec, obj, step in zip(recordings, objects, steps):
        rec_dir = Path(shard_root) / split / obj / rec
        if rec_dir not in cache:
            index = pd.read_csv(rec_dir / "frames.csv")
            t0 = pd.read_parquet(rec_dir / "signals.parquet", columns=["time_s"])["time_s"].iloc[0]
            cache[rec_dir] = (index["time_s"].to_numpy() - t0, index["file"].to_numpy())
        times, files = cache[rec_dir]
        k = int(np.argmin(np.abs(times - step / rate_hz)))
        if abs(times[k] - step / rate_hz) > 0.5:
            raise InputError(rec_dir / "frames.csv", f"no camera frame within 0.5 s of step {step}")
        paths.append(rec_dir / files[k])
    return paths


def visual_latents(vision: VisionVAE, paths: list[Path], batch: int = 256) -> np.ndarray:
    out = []
    with torch.no_grad():
        for i in range(0, len(paths), batch):
            images = np.stack([read_image(p) for p in paths[i : i + batch]])
            out.append(vision.features(images_tensor(images)).numpy())
    return np.concatenate(out).astype(np.float32)


def transfer_latent(
    vision_path, windows: dict[str, str], sequences_root, window_length: int, rate_hz: float, out_path
) -> dict:
    """The transfer artifact: phase-1 layers, and the visual latent at each window's end and start."""
    torch.set_num_threads(1)
    vision = load_vision(vision_path)
    artifact = {
        "state": {k: v for k, v in vision.state_dict().items() if k in set(MATCHING_LAYERS.values())},
        "latent_dim": vision.head.in_features,
        "latent_end": {},
        "latent_start": {},
    }
    for split, path in windows.items():
        data = np.load(path)
        ends = data["end_step"]
        for key, steps in (("latent_end", ends), ("latent_start", ends - window_length + 1)):
            frames = frames_at(sequences_root, data["recording"], data["object"], steps, split, rate_hz)
            artifact[key][split] = torch.from_numpy(visual_latents(vision, frames))
        log.info("%s: visual latents for %d windows", split, len(ends))
    torch.save(artifact, out_path)
    return artifact
