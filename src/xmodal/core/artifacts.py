"""Reading saved tensors safely: model files, transfer artifacts and checkpoints travel between labs.

Every `.pt` the pipeline writes holds only tensors and plain values (dicts, lists, numbers,
strings), so it is read with `torch.load(weights_only=True)`: a file that carries code (a pickled
object with a `__reduce__`, say) is refused before anything in it runs.
"""

from __future__ import annotations

from pathlib import Path

import torch

from xmodal.core.errors import InputError


def load_tensors(path: Path | str, what: str) -> dict:
    """The dict saved at `path`; a missing, truncated, foreign or code-carrying file is an InputError naming it."""
    path = Path(path)
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError as err:
        raise InputError(path, f"{what} is missing") from err
    except Exception as err:  # a truncated zip, a pickle with code in it, any other file
        raise InputError(
            path,
            f"is not a {what} that holds only tensors and plain values "
            f"({type(err).__name__}: {(str(err).splitlines() or [''])[0][:200]})",
        ) from err
    if not isinstance(saved, dict):
        raise InputError(path, f"is not a {what} (holds a {type(saved).__name__}, not a mapping)")
    return saved
