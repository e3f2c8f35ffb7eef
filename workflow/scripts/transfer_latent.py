from xmodal.core.logs import run_step
from xmodal.learn.transfer import transfer_latent
from xmodal.raw.metadata import read_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(
    sm.log[0],
    lambda: transfer_latent(
        sm.input.model,
        dict(zip(p.splits, sm.input.windows)),
        p.sequences,
        p.window_length,
        read_metadata(sm.input.metadata).rate_hz,
        sm.output[0],
    ),
)
