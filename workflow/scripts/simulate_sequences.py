from xmodal.core.logs import run_step
from xmodal.raw.objects import load_objects
from xmodal.sim.record import simulate_sequences

sm = snakemake  # noqa: F821 (injected by Snakemake)
run_step(
    sm.log[0],
    lambda: simulate_sequences(
        sm.output[0],
        load_objects(sm.input.objects).get(sm.wildcards.object),
        sm.params.sim,
        sm.params.split,
        sm.params.recordings,
        sm.params.first,
    ),
)
