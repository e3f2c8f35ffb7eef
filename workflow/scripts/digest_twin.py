import logging

from xmodal.core.logs import run_step
from xmodal.sim.digests import check_twin, difference_message

sm = snakemake  # noqa: F821 (injected by Snakemake)
i, p = sm.input, sm.params


def digest():
    record = check_twin(i.shards, i.snapshots, p.root, i.reference[0] if i.reference else None, sm.output[0])
    message = difference_message(record)
    if message:
        logging.getLogger("xmodal").warning(message)


run_step(sm.log[0], digest)
