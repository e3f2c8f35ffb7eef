"""The settings a phase-2 run (the paper's LSTM or the GRU reference) trains with, as one typed,
frozen object checked once where a run starts.

They arrive as a plain mapping (a rule's params, built by learn.experiments.run_settings from
learning.phase2 and learning.references.gru; or a test's or benchmark's dict). The config schema
checks the config, but training is also started from code that bypasses it, and a misspelt key in
a dict used to be read as "not set" somewhere deep in the loop. Here an unknown or missing field
fails before any data is read, naming the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

from xmodal.core.errors import InputError
from xmodal.learn.models.outputs import LOSS_BALANCES, SHAPE_LOSSES

MODELS = ("lstm", "gru")
# the architecture fields each model has and the other lacks
OWN_FIELDS = {
    "lstm": ("encoder_hidden",),
    "gru": ("units", "patch_steps", "step_encoder", "summary_readout", "dropout"),
}
SWITCH_FIELDS = {"summary_readout": bool, "dropout": float}  # the GRU's options that are not counts, as read
COUNT_FIELDS = {model: tuple(f for f in names if f not in SWITCH_FIELDS) for model, names in OWN_FIELDS.items()}
OPTIONAL_FIELDS = ("step_encoder",)  # null: the model has no such part
# what a model file written before a GRU field existed was trained as
GRU_BEFORE = {"patch_steps": 1, "step_encoder": None, "summary_readout": False, "dropout": 0.0}


@dataclass(frozen=True)
class Architecture:
    """What building an untrained model needs (and all a model file must record to be rebuilt)."""

    model: str
    shape_loss: str
    hidden: int  # the latent-sized layer: the LSTM's units, the GRU's projection
    encoder_hidden: int | None = None  # the LSTM's per-step encoder
    units: int | None = None  # the GRU's
    patch_steps: int | None = None  # the GRU's: consecutive steps read as one input
    step_encoder: int | None = None  # the GRU's: hidden width of a per-step encoder in front (None: none)
    summary_readout: bool | None = None  # the GRU's: its readout also reads window statistics per channel
    dropout: float | None = None  # the GRU's: fraction of the GRU's and the readout's inputs zeroed in training

    @classmethod
    def of_saved(cls, params: Mapping) -> Architecture:
        """The architecture a model file's params describe. Files from before the references record
        neither model nor shape loss: they hold the paper's regression LSTM; GRU files from before
        a GRU field existed were trained without it (GRU_BEFORE)."""
        model = params.get("model", "lstm")
        saved = {**GRU_BEFORE, **params}
        own = {name: None if saved[name] is None else int(saved[name]) for name in COUNT_FIELDS[model]}
        if model == "gru":
            own |= {name: read(saved[name]) for name, read in SWITCH_FIELDS.items()}
        return cls(model=model, shape_loss=params.get("shape_loss", "regression"), hidden=int(params["hidden"]), **own)


@dataclass(frozen=True)
class HapticSettings:
    """One run's training settings (the schema's learning.phase2, or learning.references.gru with the
    settings it shares), plus the torch threads of its job. Build it with `parse`."""

    model: str  # lstm | gru
    shape_loss: str  # regression | class (the GRU: always class)
    channels: str | tuple[str, ...]  # 'all', or channel and group names of the dataset
    hidden: int
    epochs: int
    min_epochs: int  # patience may stop a model only after this many epochs (0: from the first)
    patience: int | None  # None: no early stop
    batch_size: int
    lr: float
    loss_balance: str  # none | chance | uncertainty (learn.models.outputs)
    val_sequences_per_object: int
    distill_weight: float  # only read by the distill strategies
    curve_every: int
    threads: int
    encoder_hidden: int | None = None  # the LSTM's (required for it, refused for the GRU)
    units: int | None = None  # the GRU's (required for it, refused for the LSTM)
    patch_steps: int | None = None  # the GRU's, as units
    step_encoder: int | None = None  # the GRU's, as units; None: no per-step encoder
    summary_readout: bool | None = None  # the GRU's, as units
    dropout: float | None = None  # the GRU's, as units: in [0, 1)
    train_sequences: int | None = None  # None: every training sequence

    @classmethod
    def parse(cls, raw: Mapping, where: str = "run settings") -> HapticSettings:
        """Check a mapping of settings and return them typed; a wrong field fails naming it."""
        if isinstance(raw, HapticSettings):
            return raw
        model = raw.get("model")
        if model not in MODELS:
            raise InputError(f"{where}: model", f"{model!r} is not a phase-2 model; choose from {list(MODELS)}")
        others = {name for other, names in OWN_FIELDS.items() if other != model for name in names}
        defaulted = {"train_sequences"}
        allowed = {f.name for f in fields(cls)} - others
        required = allowed - defaulted
        unknown = sorted(set(raw) - allowed)
        if unknown:
            raise InputError(where, f"unknown setting(s) {unknown} for a {model} run; known: {sorted(allowed)}")
        missing = sorted(required - set(raw))
        if missing:
            raise InputError(where, f"missing setting(s) {missing} for a {model} run")
        values = dict(raw)
        if not isinstance(values["channels"], str):
            values["channels"] = tuple(values["channels"])
        settings = cls(**values)
        settings._check(where)
        return settings

    def _check(self, where: str) -> None:
        def fail(name: str, problem: str):
            raise InputError(f"{where}: {name}", f"{getattr(self, name)!r} {problem}")

        if self.shape_loss not in SHAPE_LOSSES:
            fail("shape_loss", f"is not a shape loss; choose from {list(SHAPE_LOSSES)}")
        if self.loss_balance not in LOSS_BALANCES:
            fail("loss_balance", f"is not a loss balance; choose from {list(LOSS_BALANCES)}")
        if not isinstance(self.min_epochs, int) or isinstance(self.min_epochs, bool) or self.min_epochs < 0:
            fail("min_epochs", "is not a non-negative integer")
        if self.model == "gru" and self.shape_loss != "class":
            fail("shape_loss", "is not the GRU reference's: it is trained with the class loss")
        counts = ["hidden", "epochs", "batch_size", "val_sequences_per_object", "curve_every", "threads"]
        counts += COUNT_FIELDS[self.model]
        for name in counts:
            value = getattr(self, name)
            if value is None and name in OPTIONAL_FIELDS:
                continue
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                fail(name, "is not a positive integer" + (" or null" if name in OPTIONAL_FIELDS else ""))
        for name, low in (("patience", 1), ("train_sequences", 2)):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, int) or isinstance(value, bool) or value < low):
                fail(name, f"is neither null nor an integer of at least {low}")
        if self.model == "gru":
            if not isinstance(self.summary_readout, bool):
                fail("summary_readout", "is not true or false")
            if not isinstance(self.dropout, int | float) or isinstance(self.dropout, bool) or not 0 <= self.dropout < 1:
                fail("dropout", "is not a number in [0, 1)")
        if not isinstance(self.lr, int | float) or isinstance(self.lr, bool) or not self.lr > 0:
            fail("lr", "is not a positive number")
        if not isinstance(self.distill_weight, int | float) or self.distill_weight < 0:
            fail("distill_weight", "is not a non-negative number")
        if isinstance(self.channels, str) and self.channels != "all":
            fail("channels", "is neither 'all' nor a list of channel and group names")

    @property
    def architecture(self) -> Architecture:
        own = {name: getattr(self, name) for name in OWN_FIELDS[self.model]}
        return Architecture(self.model, self.shape_loss, self.hidden, **own)

    def to_dict(self) -> dict:
        """Plain values, as a model file and the checkpoint digest record them (only this model's
        architecture field)."""
        other = {name for model, names in OWN_FIELDS.items() if model != self.model for name in names}
        out = {k: v for k, v in asdict(self).items() if k not in other}
        if isinstance(out["channels"], tuple):
            out["channels"] = list(out["channels"])
        return out
