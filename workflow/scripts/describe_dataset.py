from xmodal.core.logs import run_step
from xmodal.raw.format import write_metadata
from xmodal.sim.metadata import twin_metadata

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(
    sm.log[0],
    lambda: write_metadata(
        sm.output[0],
        twin_metadata(sm.params.name, sm.params.sim, sm.params.objects, sm.params.shape_classes),
    ),
)
